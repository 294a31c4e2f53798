//! The loop thread's real-time setup: `SCHED_FIFO`, `mlockall`, CPU affinity and a CPU wake-up
//! latency bound (`/dev/cpu_dma_latency`) — each asked for, granted or refused with the system's
//! reason, and undone when the guard drops.

/// What became of one request.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Grant {
    /// Not asked for.
    NotAsked,
    /// Granted.
    Granted,
    /// Refused, with the system's reason (e.g. `Operation not permitted`: the process needs
    /// `CAP_SYS_NICE` or an `rtprio` limit for `SCHED_FIFO`, a `memlock` limit for `mlockall`).
    Refused(String),
}

impl Grant {
    /// Whether it was granted.
    pub fn granted(&self) -> bool {
        matches!(self, Grant::Granted)
    }
}

impl std::fmt::Display for Grant {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Grant::NotAsked => write!(f, "not asked"),
            Grant::Granted => write!(f, "granted"),
            Grant::Refused(why) => write!(f, "refused: {why}"),
        }
    }
}

/// The setup in force; dropping it restores the thread's scheduling and affinity and unlocks
/// memory.
pub(crate) struct Guard {
    priority: Grant,
    lock_memory: Grant,
    cpu: Grant,
    wake_latency: Grant,
    #[cfg(target_os = "linux")]
    restore: imp::Saved,
}

impl Guard {
    pub(crate) fn granted(&self) -> super::RtSetup {
        super::RtSetup {
            priority: self.priority.clone(),
            lock_memory: self.lock_memory.clone(),
            cpu: self.cpu.clone(),
            wake_latency: self.wake_latency.clone(),
        }
    }
}

#[cfg(target_os = "linux")]
mod imp {
    use super::Grant;

    pub(crate) struct Saved {
        pub(crate) policy: Option<(libc::c_int, libc::sched_param)>,
        pub(crate) affinity: Option<libc::cpu_set_t>,
        pub(crate) locked: bool,
        /// The open `/dev/cpu_dma_latency`: the kernel keeps the request while it is open.
        pub(crate) qos: Option<std::fs::File>,
    }

    fn reason() -> String {
        std::io::Error::last_os_error().to_string()
    }

    /// Ask the kernel's PM QoS to keep every CPU out of idle states slower to leave than
    /// `us` µs, for as long as the returned file is open (0: no idle state but polling, as
    /// `cyclictest` asks by default).
    fn wake_latency(us: u32) -> Result<std::fs::File, String> {
        use std::io::Write;
        let value = i32::try_from(us)
            .map_err(|_| format!("{us} µs is past the {} µs the kernel takes", i32::MAX))?;
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .open("/dev/cpu_dma_latency")
            .map_err(|e| format!("/dev/cpu_dma_latency: {e}"))?;
        f.write_all(&value.to_ne_bytes())
            .map_err(|e| format!("/dev/cpu_dma_latency: {e}"))?;
        Ok(f)
    }

    pub(crate) fn apply(
        priority: Option<i32>,
        lock_memory: bool,
        cpu: Option<usize>,
        wake: Option<u32>,
    ) -> (Grant, Grant, Grant, Grant, Saved) {
        let mut saved = Saved {
            policy: None,
            affinity: None,
            locked: false,
            qos: None,
        };
        let priority_grant = match priority {
            None => Grant::NotAsked,
            Some(p) => {
                // SAFETY: plain system calls on the calling thread with valid out pointers.
                unsafe {
                    let old_policy = libc::sched_getscheduler(0);
                    let mut old = std::mem::zeroed::<libc::sched_param>();
                    libc::sched_getparam(0, &mut old);
                    let (lo, hi) = (
                        libc::sched_get_priority_min(libc::SCHED_FIFO),
                        libc::sched_get_priority_max(libc::SCHED_FIFO),
                    );
                    if p < lo || p > hi {
                        Grant::Refused(format!("priority {p} is outside SCHED_FIFO's {lo}..={hi}"))
                    } else {
                        let param = libc::sched_param { sched_priority: p };
                        if libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) == 0 {
                            saved.policy = Some((old_policy, old));
                            Grant::Granted
                        } else {
                            Grant::Refused(reason())
                        }
                    }
                }
            }
        };
        let lock_grant = if !lock_memory {
            Grant::NotAsked
        } else {
            // SAFETY: a plain system call.
            if unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE) } == 0 {
                saved.locked = true;
                Grant::Granted
            } else {
                Grant::Refused(reason())
            }
        };
        let cpu_grant = match cpu {
            None => Grant::NotAsked,
            Some(c) if c >= libc::CPU_SETSIZE as usize => Grant::Refused(format!(
                "CPU {c} is past the {} a set can name",
                libc::CPU_SETSIZE
            )),
            Some(c) => {
                // SAFETY: cpu_set_t is plain data; valid pointers and sizes.
                unsafe {
                    let mut old = std::mem::zeroed::<libc::cpu_set_t>();
                    let have = libc::sched_getaffinity(
                        0,
                        std::mem::size_of::<libc::cpu_set_t>(),
                        &mut old,
                    ) == 0;
                    let mut set = std::mem::zeroed::<libc::cpu_set_t>();
                    libc::CPU_SET(c, &mut set);
                    if libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set) == 0
                    {
                        if have {
                            saved.affinity = Some(old);
                        }
                        Grant::Granted
                    } else {
                        Grant::Refused(reason())
                    }
                }
            }
        };
        let wake_grant = match wake {
            None => Grant::NotAsked,
            Some(us) => match wake_latency(us) {
                Ok(f) => {
                    saved.qos = Some(f);
                    Grant::Granted
                }
                Err(why) => Grant::Refused(why),
            },
        };
        (priority_grant, lock_grant, cpu_grant, wake_grant, saved)
    }

    pub(crate) fn restore(saved: &Saved) {
        // SAFETY: the values saved by `apply` for this thread.
        unsafe {
            if let Some((policy, param)) = saved.policy {
                libc::sched_setscheduler(0, policy, &param);
            }
            if let Some(set) = saved.affinity {
                libc::sched_setaffinity(0, std::mem::size_of::<libc::cpu_set_t>(), &set);
            }
            if saved.locked {
                libc::munlockall();
            }
        }
        // the PM QoS request ends when its file closes, as `saved` drops
    }
}

#[cfg(target_os = "linux")]
pub(crate) fn apply(
    priority: Option<i32>,
    lock_memory: bool,
    cpu: Option<usize>,
    wake: Option<u32>,
) -> Guard {
    let (priority, lock_memory, cpu, wake_latency, restore) =
        imp::apply(priority, lock_memory, cpu, wake);
    Guard {
        priority,
        lock_memory,
        cpu,
        wake_latency,
        restore,
    }
}

#[cfg(not(target_os = "linux"))]
pub(crate) fn apply(
    priority: Option<i32>,
    lock_memory: bool,
    cpu: Option<usize>,
    wake: Option<u32>,
) -> Guard {
    let no = |asked: bool| {
        if asked {
            Grant::Refused("only on Linux".into())
        } else {
            Grant::NotAsked
        }
    };
    Guard {
        priority: no(priority.is_some()),
        lock_memory: no(lock_memory),
        cpu: no(cpu.is_some()),
        wake_latency: no(wake.is_some()),
    }
}

impl Drop for Guard {
    fn drop(&mut self) {
        #[cfg(target_os = "linux")]
        imp::restore(&self.restore);
    }
}
