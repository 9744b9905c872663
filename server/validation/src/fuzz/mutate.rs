//! Seeded mutations of text inputs: what a user's editor, a truncated copy or a hostile client
//! can make of a scene or a data file.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{RngCore, SeedableRng};

/// A seeded generator of cases.
pub struct Mutator {
    rng: ChaCha8Rng,
}

/// Values that break readers: extremes, non-numbers, empty, malformed numbers.
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "-1",
    "1e308",
    "-1e308",
    "1e-308",
    "nan",
    "NaN",
    "inf",
    "-inf",
    "",
    "1e9",
    "1e-9",
    "99999999999999999999",
    "2.5.3",
    "#",
    "0x10",
    "+",
    "-",
    "1,5",
    " 3 ",
    "1e400",
    "-2147483649",
    "4294967296",
];

/// Fragments to insert: unknown and real elements with wild values, XML's corners.
const FRAGMENTS: &[&str] = &[
    "<unknownthing/>",
    "<drawbox><boxfill>solid</boxfill><point x=\"0\" y=\"0\" z=\"0\" /><size x=\"1e9\" y=\"1e9\" z=\"1e9\" /></drawbox>",
    "<setmkfluid mk=\"65535\" />",
    "<setmkbound mk=\"-3\" />",
    "<fillbox x=\"nan\" y=\"0\" z=\"0\"><modefill>void</modefill><point x=\"0\" y=\"0\" z=\"0\" /><size x=\"-1\" y=\"1\" z=\"1\" /></fillbox>",
    "<![CDATA[ <case> ]]>",
    "<!-- a comment -->",
    "&amp;",
    "&#0;",
    "&undefined;",
    "<parameter key=\"TimeMax\" value=\"1e300\" />",
    "<parameter key=\"DensityDT\" value=\"9\" />",
    "<parameter key=\"StepAlgorithm\" value=\"0\" />",
    "<newvar a=\"1/0\" />",
    "<shapeout file=\"\" />",
    "<matrixreset />",
    "<move x=\"1e308\" y=\"0\" z=\"0\" />",
    "<rotate ang=\"nan\" x=\"0\" y=\"1\" z=\"0\" />",
    "<list name=\"loop\"><runlist name=\"loop\" /></list><runlist name=\"loop\" />",
    "<mvrect id=\"1\" duration=\"-1\"><vel x=\"1\" y=\"0\" z=\"0\" /></mvrect>",
    "\u{0}",
    "\u{feff}",
    "é😀",
];

impl Mutator {
    pub fn new(seed: u64) -> Mutator {
        Mutator {
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.rng.next_u64() % n as u64) as usize
        }
    }

    pub fn chance(&mut self, one_in: usize) -> bool {
        self.below(one_in) == 0
    }

    pub fn u64(&mut self) -> u64 {
        self.rng.next_u64()
    }

    /// A wild f64: ordinary, extreme or not a number.
    pub fn f64(&mut self) -> f64 {
        match self.below(8) {
            0 => f64::NAN,
            1 => f64::INFINITY * if self.chance(2) { 1.0 } else { -1.0 },
            2 => 1e300 * if self.chance(2) { 1.0 } else { -1.0 },
            3 => 0.0,
            4 => -1e-300,
            _ => (self.u64() % 20_000) as f64 / 1000.0 - 10.0,
        }
    }

    /// A random choice of `items`.
    pub fn pick<'a, T>(&mut self, items: &'a [T]) -> &'a T {
        &items[self.below(items.len())]
    }

    /// A char boundary at or before byte `i` of `s`.
    fn boundary(s: &str, mut i: usize) -> usize {
        i = i.min(s.len());
        while !s.is_char_boundary(i) {
            i -= 1;
        }
        i
    }

    /// 1 to 4 mutations of `text`.
    pub fn mutate(&mut self, text: &str) -> String {
        let mut s = text.to_string();
        for _ in 0..1 + self.below(4) {
            s = self.one(&s);
        }
        s
    }

    fn one(&mut self, s: &str) -> String {
        let n = s.len().max(1);
        let at = Self::boundary(s, self.below(n));
        let span = Self::boundary(s, at + 1 + self.below(64)).max(at);
        match self.below(7) {
            // A character changed to one that means something to XML or CSV.
            0 => {
                let c = *self.pick(&[
                    '<', '>', '/', '=', '"', '\'', '&', ';', '#', '\n', ' ', '0', '9', '.', '-', 'e', ',',
                ]);
                let end = Self::boundary(s, at + s[at..].chars().next().map_or(0, char::len_utf8));
                format!("{}{c}{}", &s[..at], &s[end..])
            }
            // A span cut.
            1 => format!("{}{}", &s[..at], &s[span..]),
            // A span doubled.
            2 => format!("{}{}{}", &s[..span], &s[at..span], &s[span..]),
            // A number (or the value of the next attribute) made extreme.
            3 => match s[at..].find(|c: char| c.is_ascii_digit()) {
                Some(k) => {
                    let start = at + k;
                    let len = s[start..]
                        .find(|c: char| !(c.is_ascii_digit() || matches!(c, '.' | 'e' | 'E' | '-' | '+')))
                        .unwrap_or(s.len() - start);
                    let v = *self.pick(NUMBERS);
                    format!("{}{v}{}", &s[..start], &s[start + len..])
                }
                None => s.to_string(),
            },
            // A fragment inserted.
            4 => {
                let f = *self.pick(FRAGMENTS);
                format!("{}{f}{}", &s[..at], &s[at..])
            }
            // Truncated.
            5 => s[..at].to_string(),
            // An attribute's name swapped for another's.
            _ => {
                let names = [
                    "x=\"", "y=\"", "z=\"", "value=\"", "mk=\"", "ref=\"", "id=\"", "name=\"",
                ];
                let (a, b) = (*self.pick(&names), *self.pick(&names));
                s.replacen(a, b, 1 + self.below(3))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mutations_are_seeded_and_change_the_text() {
        let text = "<case><a x=\"1.5\" y=\"2\" /></case>\n";
        let a: Vec<String> = {
            let mut m = Mutator::new(7);
            (0..50).map(|_| m.mutate(text)).collect()
        };
        let b: Vec<String> = {
            let mut m = Mutator::new(7);
            (0..50).map(|_| m.mutate(text)).collect()
        };
        assert_eq!(a, b);
        assert!(a.iter().filter(|s| s.as_str() != text).count() > 40);
    }
}
