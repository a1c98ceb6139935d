//! The Kilobot back-end (in progress; see issue 3). What exists so far is the robot's
//! motion model: the thesis's motor-to-wheel mapping and the per-robot wheel-bias noise of
//! eq 3.1, integrated exactly over a control step ([`motion`]). The rigid-body world
//! (rapier2d), IR messages, the ARK and compiled controllers are not written yet, and no
//! scenario can select `backend kilobot`.

pub mod motion;
