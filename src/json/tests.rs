//! The reader against serde_json's own (with `float_roundtrip`, a dev-dependency):
//! the same trees for valid documents, the same messages for malformed ones.

use super::{parse, ParseError};
use crate::rng::Rng;
use serde_json::Value;

fn serde(text: &str) -> Result<Value, String> {
    serde_json::from_str(text).map_err(|e| e.to_string())
}

fn same(text: &str) {
    let want = serde(text);
    let got = parse(text).map_err(|e| e.to_string());
    assert_eq!(got, want, "{text:?}");
}

/// Numbers in the forms JSON allows, some of them hard to round.
fn number(rng: &mut Rng) -> String {
    let x = f64::from_bits(rng.next_u64());
    match rng.below(9) {
        0 => format!("{}", rng.next_u64()),
        1 => format!("-{}", rng.next_u64() >> rng.below(64)),
        2 if x.is_finite() => format!("{x:e}"),
        3 if x.is_finite() => format!("{:.17e}", x),
        4 => format!("{}.{}", rng.below(1000), rng.next_u64()),
        5 => format!("{}e{}", rng.below(100), rng.below(700) as i64 - 350),
        6 => format!("{}{}", rng.next_u64(), rng.next_u64()),
        7 => format!("-0.{:0>20}", rng.next_u64()),
        _ => format!("{}", rng.unit()),
    }
}

fn string(rng: &mut Rng) -> String {
    const PIECES: [&str; 12] = [
        "a",
        "key",
        " ",
        "\\n",
        "\\\"",
        "\\\\",
        "\\/",
        "\\u00e9",
        "\\ud83d\\ude00",
        "é",
        "∑",
        "\\t",
    ];
    let n = rng.below(5);
    let body: String = (0..n).map(|_| *rng.choose(&PIECES)).collect();
    format!("\"{body}\"")
}

fn document(rng: &mut Rng, depth: u32) -> String {
    let ws = |rng: &mut Rng| [" ", "", "\n", "\t ", "\r\n"][rng.below(5) as usize];
    match if depth > 4 {
        rng.below(5)
    } else {
        rng.below(7)
    } {
        0 => "null".into(),
        1 => ["true", "false"][rng.below(2) as usize].into(),
        2 | 3 => number(rng),
        4 => string(rng),
        5 => {
            let items: Vec<String> = (0..rng.below(5))
                .map(|_| document(rng, depth + 1))
                .collect();
            format!("[{}{}]", ws(rng), items.join(&format!(",{}", ws(rng))))
        }
        _ => {
            let items: Vec<String> = (0..rng.below(5))
                .map(|i| format!("\"k{i}\"{}:{}", ws(rng), document(rng, depth + 1)))
                .collect();
            format!("{{{}}}", items.join(","))
        }
    }
}

#[test]
fn random_documents_read_as_serde_json_reads_them() {
    let mut rng = Rng::stream(3, &[]);
    for _ in 0..20_000 {
        same(&document(&mut rng, 0));
    }
}

#[test]
fn numbers_read_as_serde_json_reads_them() {
    let mut rng = Rng::stream(4, &[]);
    for _ in 0..50_000 {
        same(&number(&mut rng));
    }
    for text in [
        "0",
        "-0",
        "-0.0",
        "0.0",
        "1e0",
        "1E+2",
        "1e-2",
        "18446744073709551615",
        "18446744073709551616",
        "-9223372036854775808",
        "-9223372036854775809",
        "0.9999999999999999",
        "1e308",
        "1e-400",
        "0e999999999999",
        "123e-999999999999",
        "2.2250738585072011e-308",
        "4.9e-324",
        "1.7976931348623157e308",
    ] {
        same(text);
    }
}

#[test]
fn malformed_documents_get_serde_json_messages() {
    let deep_ok = format!("{}{}", "[".repeat(127), "]".repeat(127));
    let deep = format!("{}{}", "[".repeat(128), "]".repeat(128));
    let mut bad = Vec::new();
    for text in [
        "",
        " ",
        "{",
        "[",
        "[1",
        "[1,",
        "[1 2]",
        "{\"a\"",
        "{\"a\" 1}",
        "{\"a\": 1",
        "{\"a\": 1 \"b\"}",
        "{1: 2}",
        "nul",
        "nulx",
        "tru",
        "x",
        "01",
        "-",
        "-a",
        "1.",
        "1.e3",
        "1e",
        "1e+",
        "1x",
        "\"abc",
        "\"a\\x\"",
        "\"\\u12\"",
        "\"\\ud800\"",
        "\"\\ud800\\u0041\"",
        "\"\\udc00\"",
        "\"a\u{1}b\"",
        "1e309",
        "-1e309",
        "[1] x",
        "{}\n\n  }",
        "[1,]",
        "{\"a\": 1,}",
        "[,1]",
        "{,}",
        "\"\\u12g4\"",
        "[\"\\ud800\\u12\"]",
        "\"\\ud800\\\"",
        "\"\\ud800x\"",
        "[true false]",
        "{\"a\": nul}",
        "\"é\u{1}\"",
        "\n\n [1,\n 2,,]",
        &deep,
        &deep_ok,
    ] {
        let (want, got) = (serde(text), parse(text).map_err(|e| e.to_string()));
        if want != got {
            bad.push(format!("{text:?}: serde {want:?}, here {got:?}"));
        }
    }
    assert!(bad.is_empty(), "{}", bad.join("\n"));
}

#[test]
fn a_key_given_twice_is_named_with_its_object() {
    let cases = [
        (
            r#"{"a": 1, "a": 2}"#,
            r#"key "a" is given twice in the request"#,
        ),
        (
            r#"{"agent": {"cap": 1, "cap": 1}}"#,
            r#"key "cap" is given twice in agent"#,
        ),
        (
            r#"{"sets": [1, {"x": [{"y": 1, "y": 1}]}]}"#,
            r#"key "y" is given twice in sets[1].x[0]"#,
        ),
    ];
    for (text, start) in cases {
        match parse(text) {
            Err(ParseError::DuplicateKey(m)) => assert!(m.starts_with(start), "{m}"),
            other => panic!("{text}: {other:?}"),
        }
    }
}
