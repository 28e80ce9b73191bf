//! Keeping the CPUs out of idle states that are slow to leave while a training server runs
//! (Linux's CPU latency QoS, `/dev/cpu_dma_latency`).
//!
//! A sync cycle is a relay: the simulation sends perceptions and sleeps, each agent wakes,
//! answers and sleeps, a network thread wakes, reads and rings the simulation, which wakes
//! and steps. Nothing overlaps (the perception after an action must show it), so every
//! wake-up is paid in full. An idle CPU halts, and leaving a halt costs tens of microseconds
//! on a virtual machine (the hypervisor must reschedule the vCPU) and on bare metal with deep
//! C-states; measured here (a 2-vCPU Firecracker VM whose guest halt-polling is off), one
//! agent ran 1,900-2,900 cycles/s with the CPUs free to halt and 6,100-7,000 with this
//! request, 22 agents 208-250 and 287-338.
//!
//! The kernel honours a latency request for as long as the file that made it stays open, and
//! drops it when the file closes, also when the process dies, so nothing outlives the server.
//! While it holds, idle CPUs poll instead of halting: the machine draws more power when idle
//! but loses no throughput, since polling gives way to any runnable thread at once.

use std::fs::{File, OpenOptions};
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// The kernel's CPU latency QoS device.
pub const DEVICE: &str = "/dev/cpu_dma_latency";

/// Why the request was not made.
#[derive(Debug, thiserror::Error)]
pub enum CpuWakeError {
    /// The device could not be opened for writing (absent outside Linux or in some
    /// containers; root-only by default).
    #[error("cannot open {path}: {source}")]
    Open {
        /// The device.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
    /// The request could not be written.
    #[error("cannot write the latency request to {path}: {source}")]
    Write {
        /// The device.
        path: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// A held request that idle CPUs wake within `0` µs, i.e. do not halt. Dropping it ends the
/// request.
#[derive(Debug)]
pub struct CpuWake {
    _device: File,
}

impl CpuWake {
    /// Makes the request on [`DEVICE`].
    pub fn request() -> Result<CpuWake, CpuWakeError> {
        CpuWake::request_at(Path::new(DEVICE))
    }

    /// Makes the request on the device at `path`: writes the latency bound (0 µs) as the
    /// 32-bit native-endian integer the kernel reads, and keeps the file open.
    pub fn request_at(path: &Path) -> Result<CpuWake, CpuWakeError> {
        let mut device = OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|source| CpuWakeError::Open {
                path: path.to_owned(),
                source,
            })?;
        device
            .write_all(&0i32.to_ne_bytes())
            .map_err(|source| CpuWakeError::Write {
                path: path.to_owned(),
                source,
            })?;
        Ok(CpuWake { _device: device })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_a_zero_latency_bound_and_holds_the_file() {
        let dir = std::env::temp_dir().join(format!("spark-cpu-wake-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("latency");
        std::fs::write(&path, b"").unwrap();
        let held = CpuWake::request_at(&path).expect("request on a writable file");
        assert_eq!(std::fs::read(&path).unwrap(), 0i32.to_ne_bytes());
        drop(held);
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn a_missing_device_is_an_error_naming_it() {
        let path = Path::new("/nonexistent-spark-dir/cpu_dma_latency");
        let e = CpuWake::request_at(path).expect_err("no such device");
        assert!(matches!(e, CpuWakeError::Open { .. }));
        assert!(
            e.to_string()
                .contains("/nonexistent-spark-dir/cpu_dma_latency")
        );
    }
}
