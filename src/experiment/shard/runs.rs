//! `runs.bin`: a shard's runs, in the order of its jobs, as postcard bytes. Floating-point
//! values are stored as their exact bits (NaN and -0 included), so the merge rebuilds every
//! output file byte for byte; text formats would round or drop them. The same encoding of
//! one run with its (condition, replicate) is the record `experiment::keep` appends for
//! each run of an unfinished `swarm run --out` as it finishes.

use crate::ir::RunResult;

/// The bytes of `runs`.
pub fn encode_runs(runs: &[RunResult]) -> Vec<u8> {
    postcard::to_allocvec(runs).expect("run results serialise")
}

/// The runs of `bytes`, or what is wrong with them.
pub fn decode_runs(bytes: &[u8]) -> Result<Vec<RunResult>, String> {
    postcard::from_bytes(bytes).map_err(|e| format!("runs.bin cannot be read: {e}"))
}

/// The bytes of one run with the job it ran: (condition, replicate, run).
pub fn encode_job(condition: usize, replicate: u64, run: &RunResult) -> Vec<u8> {
    postcard::to_allocvec(&(condition as u64, replicate, run)).expect("run results serialise")
}

/// The (condition, replicate, run) of [`encode_job`]'s bytes, or what is wrong with them.
pub fn decode_job(bytes: &[u8]) -> Result<(u64, u64, RunResult), String> {
    postcard::from_bytes(bytes).map_err(|e| format!("a kept run cannot be read: {e}"))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ir::TrackedRobot;

    /// Values a text format would round or lose come back with the same bits.
    #[test]
    fn runs_come_back_bit_for_bit() {
        let robot = TrackedRobot {
            x: -0.0,
            y: 0.1 + 0.2,
            theta: f64::MIN_POSITIVE / 3.0,
            state: 4,
            led: [255, 0, 7],
            memory: [1.0 / 3.0; crate::ir::program::MAX_MEMORY],
        };
        let run = RunResult {
            outcome: 2,
            stop_time: 9.999_999_999_999_998,
            events: u64::MAX,
            final_values: vec![f64::NAN, f64::INFINITY, -0.0, 1e-310],
            samples: vec![(0.30000000000000004, vec![f64::NEG_INFINITY])],
            final_state: vec![-3, i64::MAX],
            tracks: vec![(1.5, vec![robot])],
            fields: vec![crate::ir::FieldFrame {
                time: 1.5,
                field: 0,
                max: 1.0 / 3.0,
                levels: vec![0, 255],
            }],
        };
        let back = decode_runs(&encode_runs(std::slice::from_ref(&run))).unwrap();
        let bits = |r: &RunResult| {
            let mut v: Vec<u64> = r.final_values.iter().map(|x| x.to_bits()).collect();
            v.push(r.stop_time.to_bits());
            v.push(r.samples[0].0.to_bits());
            v.push(r.tracks[0].1[0].x.to_bits());
            v.push(r.tracks[0].1[0].theta.to_bits());
            v
        };
        assert_eq!(bits(&back[0]), bits(&run));
        assert_eq!(back[0].final_state, run.final_state);
        assert_eq!(back[0].tracks[0].1[0].led, [255, 0, 7]);
        assert_eq!(back[0].fields, run.fields);
        assert!(decode_runs(&[0xff, 0xff]).is_err());
        let (c, k, one) = decode_job(&encode_job(3, 7, &run)).unwrap();
        assert_eq!((c, k), (3, 7));
        assert_eq!(bits(&one), bits(&run));
    }
}
