//! Bytes read as inputs, shared by the fuzz targets (`fuzz/`, cargo-fuzz on nightly) and their
//! deterministic drivers on stable (the examples `fuzz_count`, the tests `fuzz_short`):
//! no dependencies. The same bytes give the same input everywhere, so a
//! crash found by either is replayed by the other.
//!
//! A number is a tag byte and then: raw IEEE bits (NaN payloads, subnormals, anything), one of
//! the special values that break numerical code ([`SPECIAL`]), or a value spread over one of a
//! few scales, so that random bytes give mostly plausible problems and some absurd ones. The
//! drivers draw bytes from [`SplitMix`], a seeded generator: same seed, same inputs, same bits.
#![allow(dead_code)]

/// Values that break numerical code: signed zeros, NaN, the infinities, the smallest normal and
/// subnormal numbers, the largest, the planner's scale bounds and just past them, the machine
/// epsilon.
pub const SPECIAL: [f64; 20] = [
    0.0,
    -0.0,
    f64::NAN,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::MIN_POSITIVE,
    5e-324,
    f64::MAX,
    f64::MIN,
    1e100,
    1.0000000000000002e100,
    1e-100,
    9.999999999999999e-101,
    1e-300,
    1e300,
    f64::EPSILON,
    -1.0,
    1.0,
    -1e-12,
    1e-9,
];

/// The scales a spread value is drawn over: |x| ≤ scale.
const SCALES: [f64; 8] = [1e-6, 1e-3, 0.1, 1.0, 3.0, 10.0, 1e3, 1e6];

/// A cursor over fuzz bytes; past the end every read is 0.
#[derive(Debug, Clone)]
pub struct Bytes<'a> {
    data: &'a [u8],
}

impl<'a> Bytes<'a> {
    /// A cursor at the start of `data`.
    pub fn new(data: &'a [u8]) -> Self {
        Self { data }
    }
    /// Whether every byte has been read.
    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }
    /// Bytes left.
    pub fn len(&self) -> usize {
        self.data.len()
    }
    /// Every byte left, consumed.
    pub fn rest(&mut self) -> &'a [u8] {
        core::mem::take(&mut self.data)
    }
    /// The next byte (0 past the end).
    pub fn u8(&mut self) -> u8 {
        match self.data.split_first() {
            Some((&b, rest)) => {
                self.data = rest;
                b
            }
            None => 0,
        }
    }
    /// The next two bytes, little-endian.
    pub fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.u8(), self.u8()])
    }
    /// A number in `0..n` (n ≥ 1).
    pub fn below(&mut self, n: usize) -> usize {
        if n <= 256 {
            self.u8() as usize % n
        } else {
            self.u16() as usize % n
        }
    }
    /// A flag.
    pub fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }
    /// Eight bytes as IEEE bits.
    pub fn raw_f64(&mut self) -> f64 {
        let mut b = [0u8; 8];
        for x in &mut b {
            *x = self.u8();
        }
        f64::from_le_bytes(b)
    }
    /// Uniform in [0, 1] from two bytes.
    pub fn unit(&mut self) -> f64 {
        self.u16() as f64 / 65535.0
    }
    /// Any number: raw bits (1 in 8), a special value (1 in 8) or spread over a scale.
    pub fn f64(&mut self) -> f64 {
        let tag = self.u8();
        match tag & 7 {
            0 => self.raw_f64(),
            1 => SPECIAL[(tag >> 3) as usize % SPECIAL.len()],
            _ => {
                let s = SCALES[(tag >> 3) as usize & 7];
                (2.0 * self.unit() - 1.0) * s
            }
        }
    }
    /// Mostly a number in [lo, hi] (15 in 16), else [`Bytes::f64`]: plausible inputs with
    /// absurd ones mixed in.
    pub fn f64_in(&mut self, lo: f64, hi: f64) -> f64 {
        let tag = self.u8();
        if tag & 15 == 15 {
            self.f64()
        } else {
            lo + (hi - lo) * self.unit()
        }
    }
    /// Mostly a positive number in [lo, hi], spread over its decades (15 in 16), else
    /// [`Bytes::f64`].
    pub fn positive_in(&mut self, lo: f64, hi: f64) -> f64 {
        let tag = self.u8();
        if tag & 15 == 15 {
            self.f64()
        } else {
            lo * (hi / lo).powf(self.unit())
        }
    }
}

/// SplitMix64 (Steele, Lea, Flood 2014): the drivers' byte source, seeded.
#[derive(Debug, Clone)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// A number in `0..n`.
    pub fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n.max(1)
    }
    /// `buf` refilled with a random number (0 ..= `max_len`) of random bytes.
    pub fn fill(&mut self, buf: &mut Vec<u8>, max_len: usize) {
        let len = self.below(max_len as u64 + 1) as usize;
        buf.clear();
        while buf.len() < len {
            let w = self.next_u64().to_le_bytes();
            let take = (len - buf.len()).min(8);
            buf.extend_from_slice(&w[..take]);
        }
    }
}

/// Runs `case` on `inputs` inputs from `seed`, each up to `max_len` bytes; returns the inputs
/// run. A panic inside `case` is reported with the seed and the input's index and bytes (hex),
/// which replay it: `replay_hex` in the driver, or the bytes as a file for cargo-fuzz.
pub fn drive(
    name: &str,
    seed: u64,
    inputs: u64,
    max_len: usize,
    mut case: impl FnMut(&[u8]),
) -> u64 {
    let mut rng = SplitMix(seed);
    let mut buf = Vec::with_capacity(max_len);
    for k in 0..inputs {
        rng.fill(&mut buf, max_len);
        let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| case(&buf)));
        if r.is_err() {
            let hex: String = buf.iter().map(|b| format!("{b:02x}")).collect();
            panic!("fuzz {name}: seed {seed}, input {k} panicked; bytes: {hex}");
        }
    }
    inputs
}

/// Bytes from hex (a crash report of [`drive`]).
pub fn from_hex(s: &str) -> Vec<u8> {
    let s = s.trim();
    (0..s.len() / 2)
        .map(|i| u8::from_str_radix(&s[2 * i..2 * i + 2], 16).unwrap_or(0))
        .collect()
}

/// The byte ranges of the numbers in `s` (a digit, a sign or a point followed by digits).
fn numbers(s: &str) -> Vec<(usize, usize)> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit()
            || ((b[i] == b'-' || b[i] == b'.') && b.get(i + 1).is_some_and(|c| c.is_ascii_digit()));
        // not inside a word (`x1`, a key)
        let in_word = i > 0 && (b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'_');
        if starts && !in_word {
            let j = i
                + 1
                + b[i + 1..]
                    .iter()
                    .take_while(|c| c.is_ascii_digit() || matches!(c, b'.' | b'e' | b'-' | b'+'))
                    .count();
            out.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

/// `base` with 1 ..= 4 mutations drawn from the bytes: a number replaced (scaled by 0.5 ..= 1.5,
/// raw IEEE bits, or one of `values`), a line deleted, doubled or swapped with another, a line
/// `keys[k] values[v]` inserted, the text cut, or one of `punctuation` (or any character)
/// spliced in. What the structured text targets (scenario files, URDF) start from.
pub fn mutate_text(
    b: &mut Bytes,
    base: &str,
    values: &[&str],
    keys: &[&str],
    punctuation: &[char; 11],
) -> String {
    let mut s = base.to_string();
    let count = 1 + b.below(4);
    for _ in 0..count {
        match b.u8() % 16 {
            // a number replaced
            0..=6 => {
                let nums = numbers(&s);
                if nums.is_empty() {
                    continue;
                }
                let (i, j) = nums[b.below(nums.len())];
                let v = match b.u8() % 4 {
                    // a plausible change: the number scaled by 0.5 ..= 1.5
                    0 | 1 => match s[i..j].parse::<f64>() {
                        Ok(x) if s[i..j].contains(['.', 'e']) => {
                            format!("{:?}", x * (0.5 + b.unit()))
                        }
                        Ok(x) => format!("{}", (x * (0.5 + b.unit())).round() as i64),
                        Err(_) => "0".to_string(),
                    },
                    2 => match format!("{:?}", b.f64()).as_str() {
                        "NaN" => "nan".to_string(),
                        x => x.to_string(),
                    },
                    _ => values[b.below(values.len())].to_string(),
                };
                s.replace_range(i..j, &v);
            }
            // a line deleted, doubled, swapped with another
            7..=9 => {
                let mut lines: Vec<String> = s.lines().map(String::from).collect();
                if lines.is_empty() {
                    continue;
                }
                let k = b.below(lines.len());
                match b.u8() % 3 {
                    0 => {
                        lines.remove(k);
                    }
                    1 => {
                        let l = lines[k].clone();
                        lines.insert(k, l);
                    }
                    _ => {
                        let m = b.below(lines.len());
                        lines.swap(k, m);
                    }
                }
                s = lines.join("\n") + "\n";
            }
            // a key inserted
            10 | 11 => {
                let mut lines: Vec<String> = s.lines().map(String::from).collect();
                let k = b.below(lines.len() + 1);
                let line = format!(
                    "{}{}",
                    keys[b.below(keys.len())],
                    values[b.below(values.len())]
                );
                lines.insert(k, line);
                s = lines.join("\n") + "\n";
            }
            // the text cut
            12 => {
                let k = b.below(s.len() + 1);
                let k = (0..=k).rev().find(|&k| s.is_char_boundary(k)).unwrap_or(0);
                s.truncate(k);
            }
            // punctuation or a random character spliced in
            _ => {
                let k = b.below(s.len() + 1);
                let k = (0..=k).rev().find(|&k| s.is_char_boundary(k)).unwrap_or(0);
                let c = match b.u8() as usize % 12 {
                    11 => char::from_u32(b.u16() as u32).unwrap_or('?'),
                    k => punctuation[k],
                };
                s.insert(k, c);
            }
        }
    }
    s
}
