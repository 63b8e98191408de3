//! Decimal to binary64, correctly rounded: the double nearest to `digits × 10^exp10`,
//! ties to even, for any number of digits and any exponent.
//!
//! Two paths:
//! - Clinger's fast path: at most 15 digits and |exp10| ≤ 22. The digits and the power
//!   of ten are both exact doubles, so one multiplication or division rounds once, as
//!   IEEE 754 requires: the result is the correctly rounded quotient or product.
//! - Otherwise exact arithmetic on big integers: the value is the fraction N / D
//!   (N = digits·10^exp10, D = 1, or N = digits, D = 10^−exp10), scaled by a power of
//!   two so that the quotient has 66 or 67 bits, divided bit by bit, and rounded from
//!   the quotient and whether a remainder is left.
//!
//! Digits past the 780th only matter as "something nonzero follows": a halfway point
//! between two doubles has at most 767 significant digits, so the value and its
//! 780-digit truncation plus one unit in the 781st place lie on the same side of every
//! halfway point. The standard library's `str::parse::<f64>` is exact too, but its
//! tables cost the page's module 16 KB (gzip); this costs about 1 KB. Tests compare the
//! two on random and edge-case inputs.

/// Significant digits kept before the rest is folded into one sticky digit.
const MAX_DIGITS: usize = 780;

/// The double nearest to `±digits × 10^exp10` (`digits`: ASCII decimal digits, any
/// leading or trailing zeros), or `None` when it is too large to be finite.
pub(crate) fn to_f64(negative: bool, digits: &[u8], exp10: i64) -> Option<f64> {
    let magnitude = unsigned(digits, exp10)?;
    Some(if negative { -magnitude } else { magnitude })
}

fn unsigned(digits: &[u8], exp10: i64) -> Option<f64> {
    let start = digits.iter().position(|&d| d != b'0');
    let Some(start) = start else {
        return Some(0.0);
    };
    let end = digits.iter().rposition(|&d| d != b'0').unwrap_or(start) + 1;
    let mut exp10 = exp10.saturating_add((digits.len() - end) as i64);
    let mut digits = digits[start..end].to_vec();
    let n = digits.len() as i64;
    // 10^(n + exp10 − 1) ≤ value < 10^(n + exp10).
    if n.saturating_add(exp10) > 310 {
        return None;
    }
    if n.saturating_add(exp10) < -325 {
        return Some(0.0);
    }
    if n <= 15 && (-22..=22).contains(&exp10) {
        let m = digits
            .iter()
            .fold(0u64, |a, &d| a * 10 + u64::from(d - b'0')) as f64;
        let p = POW10[exp10.unsigned_abs() as usize];
        return Some(if exp10 < 0 { m / p } else { m * p }).filter(|x| x.is_finite());
    }
    if digits.len() > MAX_DIGITS {
        let dropped = digits.len() - MAX_DIGITS;
        digits.truncate(MAX_DIGITS);
        digits.push(b'1');
        exp10 += dropped as i64 - 1;
    }
    let mut num = Big::from_digits(&digits);
    let mut den = Big::one();
    if exp10 >= 0 {
        num.mul_pow10(exp10 as u32);
    } else {
        den.mul_pow10(exp10.unsigned_abs() as u32);
    }
    // value = num / den; scale by 2^shift so that the quotient has 66 or 67 bits.
    let shift = 66 - (num.bits() as i64 - den.bits() as i64);
    if shift > 0 {
        num.shl(shift as u32);
    } else {
        den.shl(shift.unsigned_abs() as u32);
    }
    let (q, sticky) = num.div_small_quotient(&den, 68);
    Some(round(q, sticky, -shift)).filter(|x| x.is_finite())
}

/// The double nearest to `(q + ε) × 2^exp2`, where ε ∈ (0, 1) when `sticky`, else 0,
/// and `q` has 66 or 67 bits.
fn round(q: u128, sticky: bool, exp2: i64) -> f64 {
    let q_bits = 128 - q.leading_zeros() as i64;
    // The leading bit's exponent, and how many bits of q the double keeps.
    let top = q_bits - 1 + exp2;
    if top > 1023 {
        return f64::INFINITY;
    }
    let keep = if top >= -1022 { 53 } else { top + 1075 };
    if keep <= 0 {
        // Below half the smallest subnormal, or exactly there (a tie, to even: 0), or
        // above it (the smallest subnormal).
        let above_half = keep == 0 && (q > 1 << (q_bits - 1) || sticky);
        return if above_half { f64::from_bits(1) } else { 0.0 };
    }
    let drop = (q_bits - keep) as u32;
    let mut m = (q >> drop) as u64;
    let rest = q & ((1u128 << drop) - 1);
    let half = 1u128 << (drop - 1);
    if rest > half || (rest == half && (sticky || m & 1 == 1)) {
        m += 1;
    }
    if keep < 53 {
        // Subnormal: the bits are the significand (2^52 is the smallest normal).
        return f64::from_bits(m);
    }
    let mut lsb = top - 52;
    if m == 1 << 53 {
        m >>= 1;
        lsb += 1;
    }
    let biased = lsb + 52 + 1023;
    if biased >= 2047 {
        return f64::INFINITY;
    }
    f64::from_bits(((biased as u64) << 52) | (m & ((1 << 52) - 1)))
}

const POW10: [f64; 23] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
    1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
];

/// A non-negative integer, 32-bit limbs, least significant first, no high zero limbs.
struct Big(Vec<u32>);

impl Big {
    fn one() -> Big {
        Big(vec![1])
    }

    fn from_digits(digits: &[u8]) -> Big {
        let mut b = Big(Vec::with_capacity(digits.len() / 9 + 1));
        for chunk in digits.chunks(9) {
            let v = chunk
                .iter()
                .fold(0u32, |a, &d| a * 10 + u32::from(d - b'0'));
            b.mul_add(10u32.pow(chunk.len() as u32), v);
        }
        b
    }

    /// self = self · m + a.
    fn mul_add(&mut self, m: u32, a: u32) {
        let mut carry = u64::from(a);
        for limb in &mut self.0 {
            let v = u64::from(*limb) * u64::from(m) + carry;
            *limb = v as u32;
            carry = v >> 32;
        }
        if carry > 0 {
            self.0.push(carry as u32);
        }
    }

    fn mul_pow10(&mut self, mut e: u32) {
        while e >= 9 {
            self.mul_add(1_000_000_000, 0);
            e -= 9;
        }
        self.mul_add(10u32.pow(e), 0);
    }

    fn bits(&self) -> u32 {
        match self.0.last() {
            Some(&top) => 32 * self.0.len() as u32 - top.leading_zeros(),
            None => 0,
        }
    }

    fn shl(&mut self, n: u32) {
        let (limbs, bits) = ((n / 32) as usize, n % 32);
        if bits > 0 {
            let mut carry = 0u32;
            for limb in &mut self.0 {
                let v = *limb;
                *limb = (v << bits) | carry;
                carry = v >> (32 - bits);
            }
            if carry > 0 {
                self.0.push(carry);
            }
        }
        self.0.splice(0..0, std::iter::repeat_n(0, limbs));
    }

    fn shr1(&mut self) {
        let mut carry = 0u32;
        for limb in self.0.iter_mut().rev() {
            let v = *limb;
            *limb = (v >> 1) | (carry << 31);
            carry = v & 1;
        }
        self.trim();
    }

    fn trim(&mut self) {
        while self.0.last() == Some(&0) {
            self.0.pop();
        }
    }

    fn ge(&self, other: &Big) -> bool {
        if self.0.len() != other.0.len() {
            return self.0.len() > other.0.len();
        }
        for (a, b) in self.0.iter().rev().zip(other.0.iter().rev()) {
            if a != b {
                return a > b;
            }
        }
        true
    }

    /// self −= other (other ≤ self).
    fn sub(&mut self, other: &Big) {
        let mut borrow = 0i64;
        for (i, limb) in self.0.iter_mut().enumerate() {
            let v = i64::from(*limb) - i64::from(other.0.get(i).copied().unwrap_or(0)) - borrow;
            borrow = i64::from(v < 0);
            *limb = v.rem_euclid(1 << 32) as u32;
        }
        self.trim();
    }

    /// The quotient self / den when it is below 2^bits (bit by bit, high first), and
    /// whether a remainder is left. Consumes self as the remainder.
    fn div_small_quotient(&mut self, den: &Big, bits: u32) -> (u128, bool) {
        let mut step = Big(den.0.clone());
        step.shl(bits - 1);
        let mut q = 0u128;
        for i in (0..bits).rev() {
            if self.ge(&step) {
                self.sub(&step);
                q |= 1 << i;
            }
            step.shr1();
        }
        (q, !self.0.is_empty())
    }
}

#[cfg(test)]
mod tests {
    use super::to_f64;
    use crate::rng::Rng;

    /// Parses `text` (a plain decimal: digits, optional point, optional exponent) the
    /// way the JSON reader splits it.
    fn parse(text: &str) -> Option<f64> {
        let (negative, rest) = match text.strip_prefix('-') {
            Some(r) => (true, r),
            None => (false, text),
        };
        let (mantissa, exp) = match rest.find(['e', 'E']) {
            Some(i) => (&rest[..i], rest[i + 1..].parse::<i64>().unwrap()),
            None => (rest, 0),
        };
        let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
        let digits = format!("{int}{frac}");
        to_f64(negative, digits.as_bytes(), exp - frac.len() as i64)
    }

    fn check(text: &str) {
        let want: f64 = text.parse().unwrap();
        let got = parse(text);
        if want.is_finite() {
            assert_eq!(got.map(f64::to_bits), Some(want.to_bits()), "{text}");
        } else {
            assert_eq!(got, None, "{text}");
        }
    }

    #[test]
    fn edge_cases_agree_with_the_standard_library() {
        for text in [
            "0",
            "-0",
            "0.000",
            "1",
            "0.1",
            "0.30000000000000004",
            "0.9999999999999999",
            "0.99999999999999994",
            "0.99999999999999995",
            "9007199254740993",
            "9007199254740992.5",
            "9007199254740993.0000000000000000001",
            "1e23",
            "8.98846567431158e307",
            "1.7976931348623157e308",
            "1.7976931348623158e308",
            "1.7976931348623159e308",
            "1e309",
            "2.2250738585072011e-308",
            "2.2250738585072012e-308",
            "2.2250738585072014e-308",
            "4.9406564584124654e-324",
            "2.4703282292062327e-324",
            "2.4703282292062328e-324",
            "2.4703282292062327208828439643411068618252990130716238221279284125033775364e-324",
            "1e-324",
            "1e-400",
            "123456789012345678901234567890e-40",
            "6.6666666666666666666666666666666666666666666666666666666666666666667e-1",
            "7.2057594037927933e16",
            "1448997445238699",
            "3.0540e-5",
            "100000000000000000000000",
            "0.000000000000000000000000000000000000000000001",
        ] {
            check(text);
        }
        // More digits than kept: the 781st and later only count as nonzero.
        let long_half = format!("9007199254740992.5{}", "0".repeat(900));
        check(&long_half);
        check(&format!("{long_half}1"));
        check(&format!("1{}e-800", "0".repeat(800)));
        check(&format!("0.{}1", "0".repeat(400)));
    }

    #[test]
    fn random_doubles_read_back_exactly() {
        let mut rng = Rng::stream(1, &[]);
        for i in 0..20_000 {
            let x = f64::from_bits(rng.next_u64());
            if !x.is_finite() {
                continue;
            }
            for text in [format!("{x:e}"), format!("{x:.16e}"), format!("{x:.19e}")] {
                check(&text);
            }
            if i % 10 == 0 {
                check(&format!("{x}"));
            }
        }
    }

    #[test]
    fn random_short_decimals_agree() {
        let mut rng = Rng::stream(2, &[]);
        for _ in 0..20_000 {
            let digits = rng.next_u64() % 1_000_000_000_000_000_000;
            let exp = (rng.next_u64() % 700) as i64 - 350;
            check(&format!("{digits}e{exp}"));
            let d = rng.next_u64() % 100_000;
            check(&format!("{d}.{:05}", rng.next_u64() % 100_000));
        }
    }
}
