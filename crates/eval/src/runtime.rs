//! Runtime statistics of a run, from the times of every `track` call measured by the harness on
//! the same machine in the same run: wall-clock and thread CPU time per frame (median and 95th
//! percentile), frames per second (frames over total wall time), mean optimiser iterations per
//! frame, and the CPU times in units of the run's calibration workload ("x reference", see
//! [`normalise`]) so that two machines can be compared.
//!
//! Wall time is what a user waits; it grows when parallel runs share the cores. CPU time of
//! the tracker's own thread (`CLOCK_THREAD_CPUTIME_ID`) is what the tracker itself spent; the
//! normalised figure divides it by the CPU time of a fixed workload measured in the same run.

use crate::metrics::Metrics;
use crate::stats::{mean, median, percentile};

/// The measured times of every `track` call of a run (ms), frame by frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameTimes<'a> {
    /// Wall-clock time of each call.
    pub wall_ms: &'a [f64],
    /// CPU time of the calling thread during each call (absent for estimates made outside
    /// artrack).
    pub cpu_ms: Option<&'a [f64]>,
}

impl<'a> FrameTimes<'a> {
    /// Wall-clock times only.
    pub fn wall(wall_ms: &'a [f64]) -> Self {
        Self {
            wall_ms,
            cpu_ms: None,
        }
    }

    /// Wall-clock and thread CPU times.
    pub fn wall_and_cpu(wall_ms: &'a [f64], cpu_ms: &'a [f64]) -> Self {
        Self {
            wall_ms,
            cpu_ms: Some(cpu_ms),
        }
    }
}

/// Runtime summary of one run.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RuntimeSummary {
    /// Median wall-clock milliseconds per frame.
    pub ms_per_frame_median: Option<f64>,
    /// 95th-percentile wall-clock milliseconds per frame.
    pub ms_per_frame_p95: Option<f64>,
    /// Median thread CPU milliseconds per frame.
    pub ms_cpu_median: Option<f64>,
    /// 95th-percentile thread CPU milliseconds per frame.
    pub ms_cpu_p95: Option<f64>,
    /// Frames per second over the whole run (wall clock).
    pub fps: Option<f64>,
    /// Mean iterations per frame.
    pub iterations_per_frame: Option<f64>,
}

/// Summarises per-frame wall times (ms), CPU times (ms) and iteration counts.
pub fn runtime_summary(wall_ms: &[f64], cpu_ms: &[f64], iterations: &[u32]) -> RuntimeSummary {
    let total_ms: f64 = wall_ms.iter().sum();
    let iterations: Vec<f64> = iterations.iter().map(|&i| f64::from(i)).collect();
    RuntimeSummary {
        ms_per_frame_median: median(wall_ms),
        ms_per_frame_p95: percentile(wall_ms, 95.0),
        ms_cpu_median: median(cpu_ms),
        ms_cpu_p95: percentile(cpu_ms, 95.0),
        fps: (total_ms > 0.0).then(|| wall_ms.len() as f64 * 1000.0 / total_ms),
        iterations_per_frame: mean(&iterations),
    }
}

impl RuntimeSummary {
    /// Writes the summary into a run's metrics.
    pub fn fill(&self, m: &mut Metrics) {
        m.ms_per_frame_median = self.ms_per_frame_median;
        m.ms_per_frame_p95 = self.ms_per_frame_p95;
        m.ms_cpu_median = self.ms_cpu_median;
        m.ms_cpu_p95 = self.ms_cpu_p95;
        m.fps = self.fps;
        m.iterations_per_frame = self.iterations_per_frame;
    }
}

/// Sets the normalised CPU times (`xref_cpu_median`, `xref_cpu_p95`: CPU ms per frame over
/// the CPU ms of one calibration workload measured in the same run), or clears them when the
/// calibration is not a positive finite number.
pub fn normalise(m: &mut Metrics, calibration_ms: f64) {
    let valid = calibration_ms.is_finite() && calibration_ms > 0.0;
    let per = |v: Option<f64>| v.filter(|_| valid).map(|v| v / calibration_ms);
    m.xref_cpu_median = per(m.ms_cpu_median);
    m.xref_cpu_p95 = per(m.ms_cpu_p95);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_of_known_times() {
        let s = runtime_summary(&[10.0, 20.0, 30.0, 40.0], &[5.0, 6.0, 7.0], &[1, 2, 3, 4]);
        assert_eq!(s.ms_per_frame_median, Some(25.0));
        assert_eq!(s.ms_cpu_median, Some(6.0));
        assert_eq!(s.fps, Some(40.0));
        assert_eq!(s.iterations_per_frame, Some(2.5));
        assert_eq!(runtime_summary(&[], &[], &[]), RuntimeSummary::default());
    }

    #[test]
    fn normalised_times_divide_by_the_calibration() {
        let mut m = Metrics {
            ms_cpu_median: Some(6.0),
            ms_cpu_p95: Some(9.0),
            ..Default::default()
        };
        normalise(&mut m, 3.0);
        assert_eq!((m.xref_cpu_median, m.xref_cpu_p95), (Some(2.0), Some(3.0)));
        normalise(&mut m, 0.0);
        assert_eq!(m.xref_cpu_median, None);
    }
}
