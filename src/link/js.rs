//! JavaScript's text forms, for messages and links that must read exactly as the page's
//! (`www/codec.js`, `www/schema.js`): `String(number)` (ECMA-262 Number::toString),
//! `toPrecision`, `toExponential`, `JSON.stringify` of a string, and `String.slice`,
//! which counts UTF-16 code units. Plain and slow: only messages and link fields go
//! through here.

/// `String(x)` in JavaScript: the shortest digits that round-trip (Rust's `{:e}` gives
/// them; [`crate::numtext::Sci`] writes it), laid out by ECMA-262 Number::toString.
pub fn number(x: f64) -> String {
    if x.is_nan() {
        return "NaN".into();
    }
    if x == 0.0 {
        return "0".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "Infinity" } else { "-Infinity" }.into();
    }
    let sign = if x < 0.0 { "-" } else { "" };
    let e = crate::numtext::Sci(x.abs()).to_string();
    let (mant, exp) = e.split_once('e').expect("{:e} writes an exponent");
    let digits: String = mant.chars().filter(|c| *c != '.').collect();
    let exp: i64 = exp.parse().expect("{:e} writes an integer exponent");
    format!("{sign}{}", layout(&digits, exp + 1))
}

/// Number::toString's layout of `digits` (no leading zero) × 10^(n − len).
fn layout(digits: &str, n: i64) -> String {
    let k = digits.len() as i64;
    if k <= n && n <= 21 {
        format!("{digits}{}", "0".repeat((n - k) as usize))
    } else if 0 < n && n <= 21 {
        format!("{}.{}", &digits[..n as usize], &digits[n as usize..])
    } else if -6 < n && n <= 0 {
        format!("0.{}{digits}", "0".repeat((-n) as usize))
    } else {
        let e = n - 1;
        let es = if e < 0 {
            format!("-{}", -e)
        } else {
            format!("+{e}")
        };
        if k == 1 {
            format!("{digits}e{es}")
        } else {
            format!("{}.{}e{es}", &digits[..1], &digits[1..])
        }
    }
}

/// `x.toPrecision(p)` in JavaScript (x finite), 1 ≤ p ≤ 100.
pub fn to_precision(x: f64, p: usize) -> String {
    if x == 0.0 {
        return if p > 1 {
            format!("0.{}", "0".repeat(p - 1))
        } else {
            "0".into()
        };
    }
    let sign = if x < 0.0 { "-" } else { "" };
    let (d, e) = crate::numtext::significant_half_up(x, p);
    let s: String = d.iter().map(|v| char::from(b'0' + v)).collect();
    if e < -6 || e >= p as i64 {
        let es = if e < 0 {
            format!("-{}", -e)
        } else {
            format!("+{e}")
        };
        return if p == 1 {
            format!("{sign}{s}e{es}")
        } else {
            format!("{sign}{}.{}e{es}", &s[..1], &s[1..])
        };
    }
    if e >= 0 {
        let n = e as usize + 1;
        if n == p {
            format!("{sign}{s}")
        } else {
            format!("{sign}{}.{}", &s[..n], &s[n..])
        }
    } else {
        format!("{sign}0.{}{s}", "0".repeat((-e - 1) as usize))
    }
}

/// `x.toExponential(0)` in JavaScript (x finite).
pub fn to_exponential0(x: f64) -> String {
    if x == 0.0 {
        return "0e+0".into();
    }
    let sign = if x < 0.0 { "-" } else { "" };
    let (d, e) = crate::numtext::significant_half_up(x, 1);
    let es = if e < 0 {
        format!("-{}", -e)
    } else {
        format!("+{e}")
    };
    format!("{sign}{}e{es}", d[0])
}

/// `JSON.stringify(x)` of a number: its `String` form, `null` when not finite.
pub fn json_number(x: f64) -> String {
    if x.is_finite() {
        number(x)
    } else {
        "null".into()
    }
}

/// Text as JavaScript holds it: UTF-16 code units, so that `slice` and `length` count
/// the way the page's do (a cut may split a surrogate pair).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Units(pub Vec<u16>);

impl Units {
    pub fn of(s: &str) -> Units {
        Units(s.encode_utf16().collect())
    }

    /// `.length`.
    pub fn len(&self) -> usize {
        self.0.len()
    }

    /// Whether `.length` is 0.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// `.slice(0, n)`.
    pub fn head(&self, n: usize) -> Units {
        Units(self.0[..n.min(self.0.len())].to_vec())
    }

    /// `JSON.stringify` of this string (ECMA-262 QuoteJSONString: lone surrogates escaped).
    pub fn quoted(&self) -> String {
        let mut out = String::from("\"");
        for r in char::decode_utf16(self.0.iter().copied()) {
            match r {
                Ok(c) => match c {
                    '"' => out.push_str("\\\""),
                    '\\' => out.push_str("\\\\"),
                    '\u{8}' => out.push_str("\\b"),
                    '\u{c}' => out.push_str("\\f"),
                    '\n' => out.push_str("\\n"),
                    '\r' => out.push_str("\\r"),
                    '\t' => out.push_str("\\t"),
                    c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04x}", c as u32)),
                    c => out.push(c),
                },
                Err(e) => out.push_str(&format!("\\u{:04x}", e.unpaired_surrogate())),
            }
        }
        out.push('"');
        out
    }

    /// As Rust text; a lone surrogate (only a cut through a pair makes one) becomes U+FFFD.
    pub fn text(&self) -> String {
        String::from_utf16_lossy(&self.0)
    }
}

/// `JSON.stringify(s.slice(0, n))`.
pub fn quoted_head(s: &str, n: usize) -> String {
    Units::of(s).head(n).quoted()
}

/// `s.length`: UTF-16 code units.
pub fn length(s: &str) -> usize {
    s.encode_utf16().count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_as_javascript_writes_them() {
        // Values and their String() forms, as Node prints them.
        for (x, s) in [
            (0.0, "0"),
            (-0.0, "0"),
            (1.5, "1.5"),
            (1000.0, "1000"),
            (0.1 + 0.2, "0.30000000000000004"),
            (1e21, "1e+21"),
            (1e20, "100000000000000000000"),
            (123456789012345680000.0, "123456789012345680000"),
            (1e-7, "1e-7"),
            (1.5e-7, "1.5e-7"),
            (0.000001, "0.000001"),
            (-2.5e-10, "-2.5e-10"),
            (9007199254740991.0, "9007199254740991"),
            (2f64.powi(53), "9007199254740992"),
            (f64::MAX, "1.7976931348623157e+308"),
            (5e-324, "5e-324"),
            (2.0 / 3.0, "0.6666666666666666"),
        ] {
            assert_eq!(number(x), s, "{x:e}");
        }
        assert_eq!(json_number(f64::INFINITY), "null");
    }

    #[test]
    fn precision_and_exponent_round_half_up_like_javascript() {
        // (123456.5).toPrecision(6) is "123457" in JS (the larger of two nearest), where
        // round-half-even would give 123456.
        assert_eq!(to_precision(123456.5, 6), "123457");
        assert_eq!(to_precision(0.97, 6), "0.970000");
        assert_eq!(to_precision(2.0 / 3.0, 6), "0.666667");
        assert_eq!(to_precision(1e-7, 6), "1.00000e-7");
        assert_eq!(to_precision(999999.5, 6), "1.00000e+6");
        assert_eq!(to_precision(-10.0, 6), "-10.0000");
        assert_eq!(to_exponential0(4294967295.0), "4e+9");
        assert_eq!(to_exponential0(9007199254740991.0), "9e+15");
        assert_eq!(to_exponential0(2.5e6), "3e+6");
        assert_eq!(to_exponential0(-1.797e308), "-2e+308");
    }

    #[test]
    fn slices_count_utf16_units_and_quote_lone_surrogates() {
        let s = "ab😀c\"\n\u{1}";
        assert_eq!(length(s), 8);
        assert_eq!(quoted_head(s, 3), "\"ab\\ud83d\"");
        assert_eq!(quoted_head(s, 99), "\"ab😀c\\\"\\n\\u0001\"");
    }
}
