//! The paper's running averager (chapter 7), a crude low-pass filter:
//!
//! ```text
//! Y_n = (U + Y_{n-1} + Y_{n-2} + … + Y_{n-a}) / (a + 1)
//! ```
//!
//! `U` the current input, `Y` the outputs, `a` the memory length. It averages the new input with
//! its own last `a` *outputs* (not inputs), so it is recursive: a step in `U` reaches its new
//! level only gradually (after one tick a step of 1 gives 1/(a+1); in steady state the output
//! equals the input). `a = 0` passes the input through. Before `a` outputs exist, the missing
//! ones are taken equal to the first input (the filter starts settled, so switching it on does
//! not pull the signal towards zero).

/// Longest memory a [`RunningAverager`] keeps.
pub const MAX_MEMORY: usize = 32;

/// One channel of the running averager, fixed memory, no allocation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RunningAverager {
    memory: usize,
    outputs: [f64; MAX_MEMORY],
    head: usize,
    sum: f64,
    primed: bool,
}

/// A memory longer than a [`RunningAverager`] keeps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("running averager memory {memory} is longer than the {max} outputs it can keep")]
pub struct MemoryTooLong {
    /// The memory asked for.
    pub memory: usize,
    /// [`MAX_MEMORY`].
    pub max: usize,
}

impl RunningAverager {
    /// An averager of memory length `memory` (0 ..= [`MAX_MEMORY`]; longer is refused).
    pub fn new(memory: usize) -> Result<Self, MemoryTooLong> {
        if memory > MAX_MEMORY {
            return Err(MemoryTooLong {
                memory,
                max: MAX_MEMORY,
            });
        }
        Ok(Self::with_memory(memory))
    }

    /// The same for a memory the caller has checked (the servo, after the controller's
    /// configuration check refused anything longer).
    pub(crate) fn with_memory(memory: usize) -> Self {
        debug_assert!(memory <= MAX_MEMORY);
        Self {
            memory: memory.min(MAX_MEMORY),
            outputs: [0.0; MAX_MEMORY],
            head: 0,
            sum: 0.0,
            primed: false,
        }
    }

    /// The memory length `a`.
    pub fn memory(&self) -> usize {
        self.memory
    }

    /// Forget the history: the next input starts the filter settled at its value.
    pub fn reset(&mut self) {
        self.primed = false;
    }

    /// Filter one input `u` (any unit; the output has the same) and return `Y_n`.
    #[inline]
    pub fn filter(&mut self, u: f64) -> f64 {
        if self.memory == 0 {
            return u;
        }
        self.filter_slow(u)
    }

    #[inline(never)]
    fn filter_slow(&mut self, u: f64) -> f64 {
        let a = self.memory;
        if !self.primed {
            self.outputs[..a].fill(u);
            self.sum = u * a as f64;
            self.head = 0;
            self.primed = true;
        }
        let y = (u + self.sum) / (a as f64 + 1.0);
        // replace the oldest output by the newest; the sum is recomputed from the ring every
        // time the ring wraps, so rounding cannot accumulate
        self.sum += y - self.outputs[self.head];
        self.outputs[self.head] = y;
        self.head += 1;
        if self.head == a {
            self.head = 0;
            self.sum = self.outputs[..a].iter().sum();
        }
        y
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Against the paper's formula evaluated directly over a stored output history (catches an
    /// average of inputs instead of outputs, an off-by-one in the memory, or a drifting sum).
    #[test]
    fn matches_the_formula_over_its_outputs() {
        for a in [0usize, 1, 2, 5, 9] {
            let mut f = RunningAverager::new(a).unwrap();
            let mut ys: Vec<f64> = Vec::new();
            let inputs: Vec<f64> = (0..200)
                .map(|k| ((k * 37 % 23) as f64 - 11.0) * 0.1 + (k as f64 * 0.05).sin())
                .collect();
            for (n, &u) in inputs.iter().enumerate() {
                let y = f.filter(u);
                // Y_{n-k} for k = 1..=a, the missing ones equal to the first input
                let past: f64 = (1..=a)
                    .map(|k| if n >= k { ys[n - k] } else { inputs[0] })
                    .sum();
                let want = (u + past) / (a as f64 + 1.0);
                assert!((y - want).abs() < 1e-12, "a = {a}, n = {n}: {y} vs {want}");
                ys.push(y);
            }
        }
    }

    /// A step of 1 gives 1/(a+1) after one tick and settles at 1 (the steady-state gain is one).
    #[test]
    fn step_response() {
        let mut f = RunningAverager::new(4).unwrap();
        assert_eq!(f.filter(0.0), 0.0);
        assert!((f.filter(1.0) - 0.2).abs() < 1e-15);
        let mut y = 0.0;
        for _ in 0..400 {
            y = f.filter(1.0);
        }
        assert!((y - 1.0).abs() < 1e-9);
    }

    /// A memory past [`MAX_MEMORY`] is refused, not shortened (catches a silent clamp).
    #[test]
    fn a_memory_too_long_is_refused() {
        assert_eq!(
            RunningAverager::new(MAX_MEMORY + 1),
            Err(MemoryTooLong {
                memory: 33,
                max: 32
            })
        );
        assert_eq!(
            RunningAverager::new(MAX_MEMORY).unwrap().memory(),
            MAX_MEMORY
        );
    }
}
