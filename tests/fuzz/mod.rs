//! What the fuzz tests share: a seeded PRNG (SplitMix64, no dependencies), the number of
//! cases (`BEAMFMU_FUZZ_CASES`, for longer runs by hand) and the seed (`BEAMFMU_FUZZ_SEED`),
//! and text mutations.
#![allow(dead_code)]

/// SplitMix64 (Steele, Lea, Flood 2014): small, fast, good enough to pick test inputs.
pub struct Rng(u64);

impl Rng {
    /// A generator from `seed`.
    pub fn new(seed: u64) -> Self {
        Rng(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next_u64() % n as u64) as usize
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    /// Uniform in [0, 1).
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// One element of `items`.
    pub fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.below(items.len())]
    }

    /// A real from the edge cases (NaN, ±Inf, ±0, subnormals, huge) or an ordinary one.
    pub fn real(&mut self) -> f64 {
        const EDGES: [f64; 14] = [
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            0.0,
            -0.0,
            5e-324,
            f64::MIN_POSITIVE,
            1e-300,
            -1e-300,
            1e300,
            -1e300,
            f64::MAX,
            1.0,
            -1.0,
        ];
        if self.chance(0.3) {
            self.pick(&EDGES)
        } else {
            (self.unit() - 0.5) * 10f64.powi(self.below(8) as i32)
        }
    }
}

/// `BEAMFMU_FUZZ_CASES` if set (a longer run by hand), else `default`.
pub fn cases(default: usize) -> usize {
    std::env::var("BEAMFMU_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

/// `BEAMFMU_FUZZ_SEED` if set, else a fixed seed (the runs are reproducible).
pub fn seed(salt: u64) -> u64 {
    std::env::var("BEAMFMU_FUZZ_SEED")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0x5eed_beaf_0000_0000)
        ^ salt
}

/// Numbers as they may be written in a text file.
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "0.0",
    "-1",
    "1e308",
    "1e309",
    "-1e309",
    "nan",
    "inf",
    "-inf",
    "1e-320",
    "4294967297",
    "18446744073709551616",
    "-9223372036854775809",
    "0.5",
    "2",
    "3",
    "-2.5",
    "1e-12",
    "\"x\"",
    "[]",
    "[1, 2]",
    "{}",
    "true",
];

/// One random edit of `text`: a line deleted, duplicated, swapped or cut; a number replaced by
/// an edge case; bytes deleted, inserted or flipped; the text truncated.
pub fn mutate(rng: &mut Rng, text: &str) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    if lines.is_empty() {
        return String::from(rng.pick(NUMBERS));
    }
    let n = lines.len();
    let at = rng.below(n);
    match rng.below(9) {
        0 => {
            lines.remove(at);
        }
        1 => {
            let l = lines[at].clone();
            lines.insert(at, l);
        }
        2 => lines.swap(at, rng.below(n)),
        3 => {
            let cut = floor_char(&lines[at], rng.below(lines[at].len() + 1));
            lines[at].truncate(cut);
        }
        4 | 5 => lines[at] = replace_number(rng, &lines[at]),
        6 => {
            let bytes = text.as_bytes();
            let cut = rng.below(bytes.len() + 1);
            return String::from_utf8_lossy(&bytes[..cut]).into_owned();
        }
        7 => {
            let junk = rng.pick(&["\0", "\"", "[", "]", "=", "\n", "#", "é", "\u{feff}", "$"]);
            let pos = floor_char(&lines[at], rng.below(lines[at].len() + 1));
            lines[at].insert_str(pos, junk);
        }
        _ => {
            let mut bytes = lines[at].clone().into_bytes();
            if !bytes.is_empty() {
                let i = rng.below(bytes.len());
                bytes[i] ^= 1 << rng.below(7);
            }
            lines[at] = String::from_utf8_lossy(&bytes).into_owned();
        }
    }
    let mut out = lines.join("\n");
    out.push('\n');
    out
}

/// The largest char boundary of `s` at or before `i`.
fn floor_char(s: &str, mut i: usize) -> usize {
    while !s.is_char_boundary(i) {
        i -= 1;
    }
    i
}

/// `line` with one of its numbers (a run of digits, signs, dots and exponents) replaced.
fn replace_number(rng: &mut Rng, line: &str) -> String {
    let is_num = |c: char| c.is_ascii_digit() || "+-.eE".contains(c);
    let starts: Vec<usize> = line
        .char_indices()
        .filter(|&(i, c)| {
            c.is_ascii_digit() && (i == 0 || !is_num(line[..i].chars().last().unwrap_or(' ')))
        })
        .map(|(i, _)| i)
        .collect();
    if starts.is_empty() {
        return format!("{line}{}", rng.pick(NUMBERS));
    }
    let start = rng.pick(&starts);
    let end = line[start..]
        .find(|c: char| !is_num(c))
        .map_or(line.len(), |e| start + e);
    format!("{}{}{}", &line[..start], rng.pick(NUMBERS), &line[end..])
}
