//! Numbers as text, character for character as Rust's `{}`, `{:e}`, `{:?}`, `{:.N}` and
//! `{:.Ne}` write an `f64`, without core's float formatting (its Grisu and Dragon code and
//! tables, about 6 KB brotli of the page's first module). The shortest digits that read
//! back as the same double come from zmij (serde_json's float writer, in every build
//! already); the exact digits a rounding needs from a small big-integer expansion of the
//! double's binary value. Rounding is half to even on those exact digits, as core's is.
//! Tests compare every form with the standard library's on special values, boundaries
//! and random bit patterns.

use std::fmt;

/// `{}` of an f64: the shortest digits that read back as `x`, without an exponent.
pub struct Num(pub f64);

/// `{:e}` of an f64: the shortest digits, as `d.ddde±x`.
pub struct Sci(pub f64);

/// `{:?}` of an f64: as [`Sci`] below 1e-4 and from 1e16 (in magnitude, zero apart),
/// else as [`Num`] with at least one digit after the point.
pub struct Dbg(pub f64);

/// `{:.N}` of an f64: `N` digits after the point, rounded half to even.
pub struct Fixed(pub f64, pub usize);

/// `{:.Ne}` of an f64: `N` digits after the mantissa's point, rounded half to even.
pub struct SciFixed(pub f64, pub usize);

/// Decimal digits `d` (each 0–9, the first non-zero, the last non-zero) and the exponent
/// `e` of a positive finite number: it is 0.d₁d₂… × 10^e.
struct Digits {
    d: Vec<u8>,
    e: i32,
}

/// The shortest digits of `x` (finite, > 0) that read back as `x`, the nearest to it of
/// those: zmij's, except where two are equally near (x's exact value has one digit more,
/// a 5), where core takes the larger and zmij the even one.
fn shortest(x: f64) -> Digits {
    let z = zmij_digits(x);
    let k = z.d.len();
    let g = exact(x);
    if g.d.len() == k + 1 && g.d[k] == 5 {
        let mut up = g;
        up.d.truncate(k);
        if carry_up(&mut up.d) {
            up.e += 1;
        }
        while up.d.last() == Some(&0) {
            up.d.pop();
        }
        return up;
    }
    z
}

/// zmij's shortest digits of `x` (finite, > 0).
fn zmij_digits(x: f64) -> Digits {
    let mut buf = zmij::Buffer::new();
    let text = buf.format_finite(x);
    let (mantissa, exp) = match text.split_once(['e', 'E']) {
        Some((m, e)) => (m, e.parse::<i32>().unwrap_or(0)),
        None => (text, 0),
    };
    let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, ""));
    let mut d: Vec<u8> = int.bytes().chain(frac.bytes()).map(|b| b - b'0').collect();
    // The point sits after `int`; leading zeros move it.
    let mut e = int.len() as i32 + exp;
    let lead = d.iter().take_while(|&&x| x == 0).count();
    d.drain(..lead);
    e -= lead as i32;
    while d.last() == Some(&0) {
        d.pop();
    }
    Digits { d, e }
}

/// Every digit of `x` (finite, > 0): its binary value m·2^k written out in decimal.
fn exact(x: f64) -> Digits {
    let bits = x.to_bits();
    let biased = ((bits >> 52) & 0x7ff) as i32;
    let frac = bits & ((1 << 52) - 1);
    let (m, k) = if biased == 0 {
        (frac, -1074)
    } else {
        (frac | (1 << 52), biased - 1075)
    };
    // Little-endian limbs of 10⁹.
    const BASE: u64 = 1_000_000_000;
    let mut n: Vec<u64> = vec![m % BASE, (m / BASE) % BASE, m / BASE / BASE];
    let mul = |n: &mut Vec<u64>, by: u64| {
        let mut carry = 0;
        for limb in n.iter_mut() {
            let v = *limb * by + carry;
            *limb = v % BASE;
            carry = v / BASE;
        }
        while carry > 0 {
            n.push(carry % BASE);
            carry /= BASE;
        }
    };
    // m·2^k = m·2^k (k ≥ 0), or m·5^−k / 10^−k (k < 0).
    let (mut left, by_two) = (k.unsigned_abs(), k >= 0);
    while left > 0 {
        let step = left.min(13);
        mul(&mut n, if by_two { 1 << step } else { 5u64.pow(step) });
        left -= step;
    }
    while n.len() > 1 && n.last() == Some(&0) {
        n.pop();
    }
    let mut d: Vec<u8> = Vec::with_capacity(n.len() * 9);
    let top = n[n.len() - 1];
    d.extend(top.to_string().bytes().map(|b| b - b'0'));
    for limb in n[..n.len() - 1].iter().rev() {
        let mut chunk = [0u8; 9];
        let mut v = *limb;
        for c in chunk.iter_mut().rev() {
            *c = (v % 10) as u8;
            v /= 10;
        }
        d.extend_from_slice(&chunk);
    }
    let e = d.len() as i32 + if by_two { 0 } else { k };
    while d.last() == Some(&0) {
        d.pop();
    }
    Digits { d, e }
}

/// Adds one unit in the last place of the digits `d`; true when it carried into a new
/// first digit (999 → 1000; an empty list becomes 1).
fn carry_up(d: &mut Vec<u8>) -> bool {
    for x in d.iter_mut().rev() {
        if *x == 9 {
            *x = 0;
        } else {
            *x += 1;
            return false;
        }
    }
    d.insert(0, 1);
    true
}

/// The first `p` significant digits of |x| (finite, non-zero), exactly `p` of them,
/// rounded half up (of two nearest, the larger: JavaScript's toPrecision and
/// toExponential), and the decimal exponent of the first.
pub fn significant_half_up(x: f64, p: usize) -> (Vec<u8>, i64) {
    let g = exact(x.abs());
    let mut d: Vec<u8> = (0..p as i64).map(|i| digit(&g, i)).collect();
    let mut e = g.e as i64 - 1;
    if digit(&g, p as i64) >= 5 && carry_up(&mut d) {
        d.truncate(p);
        e += 1;
    }
    (d, e)
}

/// The first `keep` digits of `g` rounded half to even (`keep` may be 0 or negative:
/// nothing kept, the number rounds to 0 or to one unit of the last place kept). The
/// result's digits may be empty (0) and carry into a new first digit (e grows).
fn round(g: &Digits, keep: i64) -> Digits {
    if keep >= g.d.len() as i64 {
        return Digits {
            d: g.d.clone(),
            e: g.e,
        };
    }
    if keep < 0 {
        return Digits { d: vec![], e: g.e };
    }
    let keep = keep as usize;
    let (next, rest_nonzero) = (g.d[keep], g.d.len() > keep + 1);
    let mut d = g.d[..keep].to_vec();
    let last_odd = d.last().is_some_and(|x| x % 2 == 1);
    let up = next > 5 || (next == 5 && (rest_nonzero || last_odd));
    let mut e = g.e;
    // (With nothing kept, rounding up gives one unit of the place before the first digit.)
    if up && carry_up(&mut d) {
        e += 1;
    }
    while d.last() == Some(&0) {
        d.pop();
    }
    if d.is_empty() {
        e = 0;
    }
    Digits { d, e }
}

/// The digit at place `i` (0 = the first) of `g`, 0 past its end.
fn digit(g: &Digits, i: i64) -> u8 {
    if i < 0 {
        0
    } else {
        g.d.get(i as usize).copied().unwrap_or(0)
    }
}

/// `g` as plain decimal with `decimals` digits after the point (None: as many as it has).
fn plain(out: &mut String, g: &Digits, decimals: Option<usize>) {
    let e = g.e as i64;
    if g.d.is_empty() || e <= 0 {
        out.push('0');
    } else {
        for i in 0..e {
            out.push((b'0' + digit(g, i)) as char);
        }
    }
    let decimals = decimals.unwrap_or_else(|| (g.d.len() as i64 - e).max(0) as usize);
    if decimals > 0 {
        out.push('.');
        for j in 0..decimals as i64 {
            out.push((b'0' + if g.d.is_empty() { 0 } else { digit(g, e + j) }) as char);
        }
    }
}

/// `g` as d.ddd (`decimals` digits after the point; None: as many as it has) and its
/// exponent.
fn scientific(out: &mut String, g: &Digits, decimals: Option<usize>) {
    let decimals = decimals.unwrap_or(g.d.len().saturating_sub(1));
    out.push((b'0' + digit(g, 0)) as char);
    if decimals > 0 {
        out.push('.');
        for j in 1..=decimals as i64 {
            out.push((b'0' + digit(g, j)) as char);
        }
    }
    out.push('e');
    let e = if g.d.is_empty() { 0 } else { g.e - 1 };
    out.push_str(&e.to_string());
}

/// Writes `x` as `form` does, for a finite non-zero |x|, with the sign; NaN and the
/// infinities as core writes them.
fn write(f: &mut fmt::Formatter<'_>, x: f64, form: impl Fn(&mut String, f64)) -> fmt::Result {
    let mut out = String::new();
    if x.is_nan() {
        out.push_str("NaN");
    } else {
        if x.is_sign_negative() {
            out.push('-');
        }
        if x.is_infinite() {
            out.push_str("inf");
        } else {
            form(&mut out, x.abs());
        }
    }
    f.pad(&out)
}

const ZERO: Digits = Digits {
    d: Vec::new(),
    e: 0,
};

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write(f, self.0, |out, x| {
            plain(out, &if x == 0.0 { ZERO } else { shortest(x) }, None)
        })
    }
}

impl fmt::Display for Sci {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write(f, self.0, |out, x| {
            scientific(out, &if x == 0.0 { ZERO } else { shortest(x) }, None)
        })
    }
}

impl fmt::Display for Dbg {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write(f, self.0, |out, x| {
            if x != 0.0 && !(1e-4..1e16).contains(&x) {
                scientific(out, &shortest(x), None)
            } else {
                let g = if x == 0.0 { ZERO } else { shortest(x) };
                let decimals = (g.d.len() as i64 - g.e as i64).max(1) as usize;
                plain(out, &g, Some(decimals))
            }
        })
    }
}

impl fmt::Display for Fixed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.1;
        write(f, self.0, |out, x| {
            let g = if x == 0.0 { ZERO } else { exact(x) };
            let g = round(&g, g.e as i64 + n as i64);
            plain(out, &g, Some(n))
        })
    }
}

impl fmt::Display for SciFixed {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.1;
        write(f, self.0, |out, x| {
            let g = if x == 0.0 { ZERO } else { exact(x) };
            scientific(out, &round(&g, n as i64 + 1), Some(n))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Rng;

    /// Values where formatting turns: zeros, subnormals, the largest, powers of ten and
    /// two, halves that tie, numbers just either side of a rounding.
    fn specials() -> Vec<f64> {
        let mut v = vec![
            0.0,
            -0.0,
            f64::NAN,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::MIN_POSITIVE,
            f64::from_bits(1),
            f64::from_bits(0x000f_ffff_ffff_ffff),
            f64::MAX,
            f64::MIN,
            f64::EPSILON,
            0.1,
            0.2,
            0.3,
            0.125,
            0.25,
            0.375,
            0.5,
            1.5,
            2.5,
            9.5,
            0.95,
            0.995,
            0.9995,
            99.95,
            1e21,
            1e22,
            1e-7,
            1e-6,
            123456.789,
            1.0 / 3.0,
            2.0 / 3.0,
            1e300,
            1.5e-300,
            4.35,
            2.675,
            1.005,
            -0.04,
            -0.5,
            -1.25,
        ];
        for p in -1074..=1023 {
            v.push(2f64.powi(p));
        }
        // Short binary fractions, whose exact values are short decimals: where two
        // shortest candidates tie and where roundings meet a 5.
        for m in 1..200 {
            for p in 0..80 {
                v.push(m as f64 * 2f64.powi(-p));
            }
        }
        for p in -30..=30 {
            v.push(10f64.powi(p));
            v.push(2f64.powi(p));
            v.push(5.0 * 10f64.powi(p));
        }
        v
    }

    fn cases() -> Vec<f64> {
        let mut v = specials();
        let mut rng = Rng::new(7);
        for _ in 0..20_000 {
            // Any bit pattern (every exponent), and numbers of everyday size.
            let x = f64::from_bits(rng.next_u64());
            v.push(x);
            v.push((rng.next_u64() % 2_000_000) as f64 / 1000.0 - 1000.0);
            v.push(rng.unit() * 10f64.powi((rng.next_u64() % 40) as i32 - 20));
        }
        v
    }

    #[test]
    fn num_and_sci_write_the_standard_library_s_shortest_digits() {
        for x in cases() {
            assert_eq!(Num(x).to_string(), format!("{x}"), "{:#x}", x.to_bits());
            assert_eq!(Sci(x).to_string(), format!("{x:e}"), "{:#x}", x.to_bits());
            assert_eq!(Dbg(x).to_string(), format!("{x:?}"), "{:#x}", x.to_bits());
        }
    }

    #[test]
    fn fixed_and_sci_fixed_round_as_the_standard_library_does() {
        let cases = cases();
        for n in [0, 1, 2, 3, 4, 6, 17] {
            for &x in cases.iter().step_by(if n > 4 { 7 } else { 1 }) {
                if x.abs() > 1e30 && n > 0 {
                    continue; // (covered at n = 0; long strings)
                }
                assert_eq!(
                    Fixed(x, n).to_string(),
                    format!("{x:.n$}"),
                    "{:#x} .{n}",
                    x.to_bits()
                );
                assert_eq!(
                    SciFixed(x, n).to_string(),
                    format!("{x:.n$e}"),
                    "{:#x} .{n}e",
                    x.to_bits()
                );
            }
        }
        // Every digit of a double's exact value.
        for x in specials() {
            assert_eq!(SciFixed(x, 1100).to_string(), format!("{x:.1100e}"), "{x}");
        }
    }

    #[test]
    fn significant_digits_round_half_up_on_the_exact_value() {
        // The plain reading: core's exact expansion, rounded half up digit by digit.
        let plain = |x: f64, p: usize| {
            let e = format!("{:.1100e}", x.abs());
            let (mant, exp) = e.split_once('e').unwrap();
            let all: Vec<u8> = mant
                .bytes()
                .filter(|b| *b != b'.')
                .map(|b| b - b'0')
                .collect();
            let (mut d, mut exp) = (all[..p].to_vec(), exp.parse::<i64>().unwrap());
            if all[p] >= 5 && carry_up(&mut d) {
                d.truncate(p);
                exp += 1;
            }
            (d, exp)
        };
        for x in cases()
            .into_iter()
            .filter(|x| x.is_finite() && *x != 0.0)
            .step_by(3)
        {
            for p in [1, 2, 3, 7, 17, 21] {
                assert_eq!(
                    significant_half_up(x, p),
                    plain(x, p),
                    "{:#x} {p}",
                    x.to_bits()
                );
            }
        }
        assert_eq!(significant_half_up(9.96, 2), (vec![1, 0], 1));
        assert_eq!(significant_half_up(0.125, 2), (vec![1, 3], -1));
    }

    #[test]
    fn widths_pad_as_for_numbers_written_by_core() {
        assert_eq!(format!("{:>8}", Fixed(2.5, 1)), format!("{:>8.1}", 2.5));
        assert_eq!(format!("{:<6}|", Num(0.5)), format!("{:<6}|", 0.5));
    }
}
