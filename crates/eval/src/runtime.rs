//! Runtime statistics of a run, from the wall-clock time of every `track` call measured by the
//! harness on the same machine in the same run: median and 95th-percentile milliseconds per
//! frame, frames per second (frames over total time), and mean optimiser iterations per frame.

use crate::stats::{mean, median, percentile};

/// Runtime summary of one run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RuntimeSummary {
    /// Median milliseconds per frame.
    pub ms_per_frame_median: Option<f64>,
    /// 95th-percentile milliseconds per frame.
    pub ms_per_frame_p95: Option<f64>,
    /// Frames per second over the whole run.
    pub fps: Option<f64>,
    /// Mean iterations per frame.
    pub iterations_per_frame: Option<f64>,
}

/// Summarises per-frame times (ms) and iteration counts.
pub fn runtime_summary(ms_per_frame: &[f64], iterations: &[u32]) -> RuntimeSummary {
    let total_ms: f64 = ms_per_frame.iter().sum();
    let iterations: Vec<f64> = iterations.iter().map(|&i| f64::from(i)).collect();
    RuntimeSummary {
        ms_per_frame_median: median(ms_per_frame),
        ms_per_frame_p95: percentile(ms_per_frame, 95.0),
        fps: (total_ms > 0.0).then(|| ms_per_frame.len() as f64 * 1000.0 / total_ms),
        iterations_per_frame: mean(&iterations),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_known_times() {
        let s = runtime_summary(&[10.0, 20.0, 30.0, 40.0], &[1, 2, 3, 4]);
        assert_eq!(s.ms_per_frame_median, Some(25.0));
        assert_eq!(s.fps, Some(40.0));
        assert_eq!(s.iterations_per_frame, Some(2.5));
        assert_eq!(runtime_summary(&[], &[]), RuntimeSummary::default());
    }
}
