//! Numbers of a text table at memory speed: the short decimals that loggers write
//! (`0.4953254876`, `-12.5`, `1.25e-3`) are read with Clinger's exact fast path, every other
//! cell by `fast-float2`. Both round correctly, so a value is the same to the bit whichever path
//! reads it.
//!
//! Clinger's fast path: a decimal `m * 10^e` whose digits `m` fit in 53 bits and whose power
//! `|e| <= 22` is exact as `m as f64 * 10^e` or `m as f64 / 10^-e`: both operands are exact
//! `f64` values, and IEEE 754 rounds the one product or quotient correctly.

/// Powers of ten that are exact in `f64` (10^0 ..= 10^22).
const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// Largest mantissa of the fast path (2^53).
const MAX_EXACT: u64 = 1 << 53;

/// A decimal at the start of `bytes`, as written: `[+-]digits[.digits][(e|E)[+-]digits]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Scanned {
    /// The digits as an integer (at most 19 of them).
    pub mantissa: u64,
    /// Digits after the point.
    pub fraction_digits: u32,
    /// The written exponent.
    pub exponent: i32,
    /// A leading `-`.
    pub negative: bool,
    /// Neither a point nor an exponent.
    pub integral: bool,
    /// Bytes taken.
    pub len: usize,
}

/// The value of 8 ASCII digits (little-endian `v`, first digit in the low byte), in three
/// multiplications (SWAR: pairs, then quadruples, then the eight).
#[inline]
fn eight_digits_value(v: u64) -> u64 {
    const MASK: u64 = 0x0000_00FF_0000_00FF;
    const MUL1: u64 = 0x000F_4240_0000_0064; // 100 + (1000000 << 32)
    const MUL2: u64 = 0x0000_2710_0000_0001; // 1 + (10000 << 32)
    let v = v.wrapping_sub(0x3030_3030_3030_3030);
    let v = v.wrapping_mul(10).wrapping_add(v >> 8);
    (v & MASK)
        .wrapping_mul(MUL1)
        .wrapping_add(((v >> 16) & MASK).wrapping_mul(MUL2))
        >> 32
}

/// Powers of ten as integers, for a run of fewer than eight digits.
const POW10_U64: [u64; 9] = [
    1,
    10,
    100,
    1_000,
    10_000,
    100_000,
    1_000_000,
    10_000_000,
    100_000_000,
];

/// How many of the 8 bytes of `v` (little-endian, first byte low) are ASCII digits before the
/// first that is not (0..=8). The lowest flagged byte is exact: a digit neither borrows in the
/// subtraction nor carries in the addition, so nothing below the first non-digit disturbs it.
#[inline]
fn leading_digits(v: u64) -> usize {
    let a = v.wrapping_add(0x4646_4646_4646_4646);
    let b = v.wrapping_sub(0x3030_3030_3030_3030);
    ((a | b) & 0x8080_8080_8080_8080).trailing_zeros() as usize / 8
}

/// Reads digits from `bytes[*i..]` into `mantissa`, eight bytes at a time: a run of `n < 8`
/// digits is shifted to the top of its word and the bytes below it filled with `'0'`, so the one
/// SWAR conversion reads it too. Returns how many digits.
#[inline]
fn digits(bytes: &[u8], i: &mut usize, mantissa: &mut u64) -> u32 {
    let start = *i;
    while let Some(chunk) = bytes.get(*i..*i + 8) {
        let v = u64::from_le_bytes(chunk.try_into().unwrap_or([0; 8]));
        let n = leading_digits(v);
        if n == 8 {
            *mantissa = mantissa
                .wrapping_mul(100_000_000)
                .wrapping_add(eight_digits_value(v));
            *i += 8;
            continue;
        }
        if n > 0 {
            let shift = 8 * (8 - n) as u32;
            let padded = (v << shift) | (0x3030_3030_3030_3030 >> (64 - shift));
            *mantissa = mantissa
                .wrapping_mul(POW10_U64[n])
                .wrapping_add(eight_digits_value(padded));
            *i += n;
        }
        return (*i - start) as u32;
    }
    while let Some(&c) = bytes.get(*i) {
        let d = c.wrapping_sub(b'0');
        if d > 9 {
            break;
        }
        *mantissa = mantissa.wrapping_mul(10).wrapping_add(u64::from(d));
        *i += 1;
    }
    (*i - start) as u32
}

/// Scans a decimal at the start of `bytes`; `None` when there is none that this scanner takes
/// whole (more than 19 digits, no digit, an exponent without digits or beyond +-9999).
#[inline]
pub(crate) fn scan(bytes: &[u8]) -> Option<Scanned> {
    let mut i = 0;
    let negative = match bytes.first()? {
        b'-' => {
            i = 1;
            true
        }
        b'+' => {
            i = 1;
            false
        }
        _ => false,
    };
    let mut mantissa: u64 = 0;
    let int_digits = digits(bytes, &mut i, &mut mantissa);
    let mut integral = true;
    let mut fraction_digits = 0u32;
    if bytes.get(i) == Some(&b'.') {
        integral = false;
        i += 1;
        fraction_digits = digits(bytes, &mut i, &mut mantissa);
    }
    let all = int_digits + fraction_digits;
    if all == 0 || all > 19 {
        return None;
    }
    let mut exponent = 0i32;
    if let Some(b'e' | b'E') = bytes.get(i) {
        integral = false;
        i += 1;
        let negative_e = match bytes.get(i) {
            Some(b'-') => {
                i += 1;
                true
            }
            Some(b'+') => {
                i += 1;
                false
            }
            _ => false,
        };
        let start = i;
        while let Some(&c) = bytes.get(i) {
            let d = c.wrapping_sub(b'0');
            if d > 9 || i - start >= 4 {
                break;
            }
            exponent = exponent * 10 + i32::from(d);
            i += 1;
        }
        if i == start || bytes.get(i).is_some_and(u8::is_ascii_digit) {
            return None;
        }
        if negative_e {
            exponent = -exponent;
        }
    }
    Some(Scanned {
        mantissa,
        fraction_digits,
        exponent,
        negative,
        integral,
        len: i,
    })
}

impl Scanned {
    /// The value by Clinger's fast path: `m * 10^e`, or `m / 10^-e` for a negative power, one
    /// correctly rounded operation on exact operands; `None` outside the fast path.
    #[inline]
    pub fn exact_f64(&self) -> Option<f64> {
        if self.mantissa > MAX_EXACT {
            return None;
        }
        let e = self.exponent - self.fraction_digits as i32;
        let m = self.mantissa as f64;
        let m = if self.negative { -m } else { m };
        if e >= 0 {
            Some(m * *POW10.get(e as usize)?)
        } else {
            Some(m / *POW10.get((-e) as usize)?)
        }
    }
}

/// The whole of `cell` as a number: Clinger's fast path where it applies, else `fast-float2`
/// (which also reads `inf` and `nan`); `None` if the cell is not a number.
pub(crate) fn parse_f64(cell: &[u8]) -> Option<f64> {
    if let Some(s) = scan(cell)
        && s.len == cell.len()
        && let Some(v) = s.exact_f64()
    {
        return Some(v);
    }
    fast_float2::parse::<f64, _>(cell).ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn reference(cell: &[u8]) -> Option<f64> {
        fast_float2::parse::<f64, _>(cell).ok()
    }

    #[test]
    fn the_fast_path_reads_what_loggers_write_to_the_bit() {
        for s in [
            "0",
            "-0",
            "0.4953254876",
            "-12.5",
            "1.25e-3",
            "1.",
            ".5",
            "+3",
            "9007199254740992",
            "9007199254740993",
            "12345678901234567890",
            "1e22",
            "1e23",
            "4.9e-324",
            "1.7976931348623157e308",
            "1e",
            "1e+",
            "e5",
            ".",
            "-",
            "inf",
            "nan",
            "1,5",
            "0x10",
            "1e00005",
            "00000000000000000000001",
        ] {
            let got = parse_f64(s.as_bytes());
            let want = reference(s.as_bytes());
            assert_eq!(
                got.map(f64::to_bits),
                want.map(f64::to_bits),
                "`{s}`: {got:?} vs {want:?}"
            );
        }
    }

    #[test]
    fn scan_reports_the_digits_and_the_length() {
        let s = scan(b"-12.50e1,3").unwrap();
        assert_eq!(
            (s.mantissa, s.fraction_digits, s.exponent, s.negative, s.len),
            (1250, 2, 1, true, 8)
        );
        assert!(scan(b"12").unwrap().integral);
        let s = scan(b"1234567890123456789,").unwrap();
        assert_eq!((s.mantissa, s.len), (1_234_567_890_123_456_789, 19));
        let s = scan(b"0.12345678901234567").unwrap();
        assert_eq!(
            (s.mantissa, s.fraction_digits),
            (12_345_678_901_234_567, 17)
        );
        assert!(scan(b"12345678901234567890").is_none());
        assert_eq!(
            eight_digits_value(u64::from_le_bytes(*b"12345678")),
            12_345_678
        );
        assert_eq!(leading_digits(u64::from_le_bytes(*b"1234/678")), 4);
        assert_eq!(leading_digits(u64::from_le_bytes(*b"1234:678")), 4);
        assert!(!scan(b"12.").unwrap().integral);
        for (text, n) in [
            (b"12345678", 8),
            (b"1234567\n", 7),
            (b"0.602889", 1),
            (b"-1234567", 0),
            (b"99/:0000", 2),
            (b"9\xff000000", 1),
        ] {
            assert_eq!(leading_digits(u64::from_le_bytes(*text)), n, "{text:?}");
        }
    }

    proptest! {
        #[test]
        fn any_float_written_any_way_reads_back_as_fast_float2_reads_it(
            v in proptest::num::f64::ANY,
            digits in 1usize..18,
            style in 0u8..3,
        ) {
            let text = match style {
                0 => format!("{v}"),
                1 => format!("{v:.digits$}"),
                _ => format!("{v:.digits$e}"),
            };
            let got = parse_f64(text.as_bytes()).map(f64::to_bits);
            let want = reference(text.as_bytes()).map(f64::to_bits);
            prop_assert_eq!(got, want, "{}", text);
        }

        #[test]
        fn digit_runs_of_any_length_read_as_their_integer(
            run in "[0-9]{0,19}",
            after in "[^0-9]{0,9}",
        ) {
            let text = format!("{run}{after}");
            let (mut i, mut m) = (0, 0u64);
            let n = digits(text.as_bytes(), &mut i, &mut m);
            prop_assert_eq!((n as usize, i), (run.len(), run.len()));
            prop_assert_eq!(m, run.parse::<u64>().unwrap_or(0));
        }

        #[test]
        fn short_decimals_take_the_fast_path(m in 0u64..(1 << 53), point in 0u32..16) {
            let digits = m.to_string();
            let text = if (point as usize) < digits.len() {
                let (a, b) = digits.split_at(digits.len() - point as usize);
                format!("{a}.{b}")
            } else {
                digits.clone()
            };
            let s = scan(text.as_bytes()).unwrap();
            prop_assert_eq!(s.len, text.len());
            prop_assert!(s.exact_f64().is_some());
            prop_assert_eq!(parse_f64(text.as_bytes()).map(f64::to_bits), reference(text.as_bytes()).map(f64::to_bits));
        }
    }
}
