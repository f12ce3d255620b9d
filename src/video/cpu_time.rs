//! Process CPU time for benchmarks (load-robust, unlike wall time on a shared machine).
//!
//! Read from `/proc/self/stat`, so Linux only (elsewhere `None`). Hazards: children's time
//! (ffmpeg) is only counted once they have been waited for, and the tick length is taken as
//! 1/100 s (USER_HZ on every mainstream Linux kernel), so resolution is 10 ms per reading.

/// CPU seconds (user + system) of this process, and of its waited-for children.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CpuTime {
    pub own_s: f64,
    pub children_s: f64,
}

const TICK_S: f64 = 0.01;

impl CpuTime {
    /// Now, or `None` where `/proc/self/stat` cannot be read.
    pub fn now() -> Option<Self> {
        let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
        // Fields after the parenthesised command name: state is field 3; utime, stime,
        // cutime, cstime are fields 14..=17.
        let rest = stat.rsplit_once(')')?.1;
        let f: Vec<f64> = rest
            .split_whitespace()
            .skip(11)
            .take(4)
            .map(|v| v.parse().ok())
            .collect::<Option<_>>()?;
        (f.len() == 4).then(|| Self {
            own_s: (f[0] + f[1]) * TICK_S,
            children_s: (f[2] + f[3]) * TICK_S,
        })
    }

    /// CPU time spent since `earlier`: (own, children) seconds.
    pub fn since(&self, earlier: &Self) -> (f64, f64) {
        (
            self.own_s - earlier.own_s,
            self.children_s - earlier.children_s,
        )
    }
}

/// The 1-minute load average, if known (reported next to timings).
pub fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cpu_time_grows_with_work() {
        let Some(a) = CpuTime::now() else { return };
        let mut x = 0u64;
        let t = std::time::Instant::now();
        while t.elapsed().as_millis() < 60 {
            x = x.wrapping_mul(6364136223846793005).wrapping_add(1);
        }
        std::hint::black_box(x);
        let b = CpuTime::now().expect("readable twice");
        let (own, _) = b.since(&a);
        assert!(own > 0.0, "own CPU time {own}");
    }
}
