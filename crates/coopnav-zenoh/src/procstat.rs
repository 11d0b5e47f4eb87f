//! CPU time and peak memory of the current process, for the run summary.
//!
//! The CPU time is `scenarios`' own measure
//! ([`scenarios::run::process_cpu_seconds`]: `CLOCK_PROCESS_CPUTIME_ID`
//! through the `cpu-time` crate, every thread, no assumption on the kernel's
//! tick rate), so that a `launch` summary and a `scenarios run` summary
//! count CPU time alike. The peak resident memory has no portable call in
//! the dependency tree: it is Linux's `VmHWM` of `/proc/self/status`, and 0
//! elsewhere.

/// CPU time (user + system, all threads) of this process `[ms]`, 0 if
/// unknown.
pub fn cpu_ms() -> u64 {
    scenarios::run::process_cpu_seconds().map_or(0, |s| (s * 1000.0) as u64)
}

/// Peak resident set size of this process (`VmHWM`) `[KiB]`, 0 if unknown.
pub fn max_rss_kib() -> u64 {
    let Ok(status) = std::fs::read_to_string("/proc/self/status") else {
        return 0;
    };
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.split_whitespace().next())
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}

#[cfg(test)]
mod tests {
    #[test]
    fn reads_something_on_linux() {
        if cfg!(target_os = "linux") {
            assert!(super::max_rss_kib() > 0);
        }
        // CPU time only grows.
        let a = super::cpu_ms();
        let mut x = 0u64;
        for i in 0..2_000_000u64 {
            x = x.wrapping_mul(31).wrapping_add(i);
        }
        assert!(super::cpu_ms() >= a, "{x}");
    }
}
