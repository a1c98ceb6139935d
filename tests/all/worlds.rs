//! The kilobot world's ch. 6 parts end to end (scenarios in `tests/worlds/`): deposits that
//! robots sense with their antennae, the collision switch, the double-bridge boxes in the
//! physics and the wall raster, and per-source and per-path columns that are the same on
//! any number of threads.

use crate::common;
use swarmlang::backend::kilobot::setup::Setup;

fn world(name: &str) -> std::path::PathBuf {
    common::root().join("tests/worlds").join(name)
}

/// The final value of column `name` in every run of condition 0.
fn finals(
    x: &swarmlang::experiment::Experiment,
    r: &swarmlang::experiment::Results,
    name: &str,
) -> Vec<f64> {
    let plan = &x.conditions[0].plan;
    let k = plan
        .observables
        .iter()
        .position(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("no column {name}"));
    r.runs[0].iter().map(|run| run.final_values[k]).collect()
}

/// Each robot senses the drops the other one deposits 6 cm ahead of it; without drops
/// nothing is sensed.
#[test]
fn robots_sense_what_others_deposit() {
    let (x, r) = common::run(&world("trail_sensing.swarm"), &[], None, 1);
    assert_eq!(
        r.runs[0][0].final_state,
        vec![0, 2],
        "{:?}",
        finals(&x, &r, "msd")
    );
    let (_, r) = common::run(&world("trail_sensing.swarm"), &[("drop", 0.0)], None, 1);
    assert_eq!(r.runs[0][0].final_state, vec![2, 0]);
}

/// Head on at 1 cm/s for 15 s: bodies stop each other (disc centres 10 cm apart, each
/// moves (10 - 3.3) / 2 = 3.35 cm until the 16.5 mm discs touch), and without robot
/// collisions each drives its full 14.9 cm.
#[test]
fn robots_pass_through_each_other_when_collisions_are_off() {
    let msd = |collide: f64| {
        let (x, r) = common::run(&world("collisions.swarm"), &[("collide", collide)], None, 1);
        finals(&x, &r, "msd")[0]
    };
    let (blocked, free) = (msd(1.0), msd(0.0));
    assert!(
        (blocked.sqrt() - 0.0335).abs() < 0.003,
        "{}",
        blocked.sqrt()
    );
    assert!((free.sqrt() - 0.149).abs() < 0.003, "{}", free.sqrt());
}

/// The double bridge of Fig 6.5: six boxes while both paths are open, a raster that marks
/// the bar and the apexes of the V and the Λ but not the paths below and above them, and
/// two path counters.
#[test]
fn the_double_bridge_is_written_with_boxes() {
    let x = common::prepare_text(
        "double_bridge.swarm",
        &std::fs::read_to_string(world("double_bridge.swarm")).unwrap(),
    );
    let setup = x.conditions[0].plan.world::<Setup>().unwrap();
    assert_eq!(
        setup.env.boxes.len(),
        6,
        "the two boxes of zero size are left out"
    );
    let raster = swarmlang::backend::kilobot::raster::Raster::new(
        2.0,
        2.0,
        1000.0,
        &setup.env.raster_boxes,
        0.01,
    );
    let wall = |x: f64, y: f64| {
        let (i, j) = raster.cell_of(x, y);
        raster.is_wall(i, j)
    };
    // Bar along y = 0, the vertical bar, the V apex (0, -0.2) and the Λ apex (0, 0.6).
    for (x, y) in [
        (0.5, 0.0),
        (-0.5, 0.0),
        (0.0, 0.4),
        (0.0, -0.18),
        (0.0, 0.58),
    ] {
        assert!(wall(1.0 + x, 1.0 + y), "({x}, {y}) is wall");
    }
    // The short path passes under the V, the long one over the Λ.
    for (x, y) in [
        (0.0, -0.3),
        (0.0, 0.7),
        (0.3, -0.3),
        (-0.3, 0.7),
        (-0.75, 0.0),
    ] {
        assert!(!wall(1.0 + x, 1.0 + y), "({x}, {y}) is free");
    }
    let names: Vec<&str> = x.conditions[0]
        .plan
        .observables
        .iter()
        .map(|(n, _)| n.as_str())
        .collect();
    assert!(
        names.contains(&"on_path[1]") && names.contains(&"on_path[2]"),
        "{names:?}"
    );
    assert!(names.contains(&"collected[1]"), "{names:?}");
}

/// Fields, items, sensors and path counters draw nothing random of their own: the runs are
/// the same on one and on two threads, and items are collected.
#[test]
fn foraging_columns_are_the_same_on_any_thread_count() {
    let path = world("forage.swarm");
    let (x, one) = common::run(&path, &[], None, 1);
    let (_, two) = common::run(&path, &[], None, 2);
    assert_eq!(one.runs, two.runs);
    let collected: f64 = finals(&x, &one, "collected[1]").iter().sum::<f64>()
        + finals(&x, &one, "collected[2]").iter().sum::<f64>();
    assert!(collected > 0.0, "no item was delivered");
    for run in &one.runs[0] {
        for (_, values) in &run.samples {
            assert!(values.iter().all(|v| v.is_finite()), "{values:?}");
        }
    }
}

/// A controller (`when` on `pheromone_sectors`, an `entry` LED action, `on ark message`
/// on `led_blue`) reacting to the world's sensors: both robots sense the other's drops and
/// end confirmed; without drops both keep waiting. The deposit condition's own input
/// (`wall_sectors`) takes the slot after the program's inputs, each read by its sensor.
#[test]
fn a_controller_reacts_to_the_ark_sensors() {
    use swarmlang::backend::kilobot::sensors::Sensor;
    use swarmlang::ir::catalogue::kilobot::input;
    let (x, r) = common::run(&world("trail_controller.swarm"), &[], None, 1);
    assert_eq!(r.runs[0][0].final_state, vec![0, 0, 2]);
    let setup = x.conditions[0].plan.world::<Setup>().unwrap();
    let program = setup.program.as_ref().unwrap();
    assert_eq!(
        program.inputs,
        ["pheromone_sectors", "led_blue", "wall_sectors"]
    );
    assert_eq!(
        setup.sensors,
        [
            Sensor::Ark(input::PHEROMONE_SECTORS),
            Sensor::Ark(input::LED_RED + 2),
            Sensor::Ark(input::WALL_SECTORS),
        ]
    );
    let (_, r) = common::run(&world("trail_controller.swarm"), &[("drop", 0.0)], None, 1);
    assert_eq!(r.runs[0][0].final_state, vec![2, 0, 0]);
}
