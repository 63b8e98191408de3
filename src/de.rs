//! Deserialisation helpers shared by the request structs.

use serde::{Deserialize, Deserializer};

/// A count or size read from a request as a `u32` and held as `usize`. Reading it as
/// `usize` would accept 2^32 and more natively but not in wasm (32-bit `usize`), so the
/// same request would be refused with different messages; every limit a request meets
/// is far below 2^32.
pub(crate) fn u32_usize<'de, D: Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    u32::deserialize(d).map(|v| v as usize)
}

/// Where a JSON value is in a request, built as the parser descends and written out
/// only for a message (a request's long arrays cost no text per element).
#[derive(Clone, Copy)]
enum Place<'a> {
    Root,
    Key(&'a Place<'a>, &'a str),
    Index(&'a Place<'a>, usize),
}

impl std::fmt::Display for Place<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Place::Root => Ok(()),
            Place::Key(Place::Root, k) => write!(f, "{k}"),
            Place::Key(p, k) => write!(f, "{p}.{k}"),
            Place::Index(p, i) => write!(f, "{p}[{i}]"),
        }
    }
}

/// A JSON document parsed into a [`serde_json::Value`] exactly as `serde_json` parses
/// it (the same numbers, strings, nesting limit), except that an object giving a key
/// twice is refused: `serde_json`'s map keeps the last value silently. `Err(Some(..))`
/// names the key and its object (`"window"` in the request, `"cap"` in `agent`);
/// `Err(None)` is any other malformed JSON, whose message is `serde_json`'s.
pub(crate) fn parse_unique_keys(
    text: &str,
) -> std::result::Result<serde_json::Value, (serde_json::Error, Option<String>)> {
    use serde::de::DeserializeSeed;
    let duplicate = std::cell::RefCell::new(None);
    let mut de = serde_json::Deserializer::from_str(text);
    let seed = ValueSeed {
        place: Place::Root,
        duplicate: &duplicate,
    };
    let out = seed.deserialize(&mut de).and_then(|v| de.end().map(|_| v));
    out.map_err(|e| (e, duplicate.into_inner()))
}

struct ValueSeed<'a> {
    place: Place<'a>,
    duplicate: &'a std::cell::RefCell<Option<String>>,
}

impl<'de> serde::de::DeserializeSeed<'de> for ValueSeed<'_> {
    type Value = serde_json::Value;

    fn deserialize<D: Deserializer<'de>>(self, d: D) -> Result<serde_json::Value, D::Error> {
        d.deserialize_any(self)
    }
}

impl<'de> serde::de::Visitor<'de> for ValueSeed<'_> {
    type Value = serde_json::Value;

    fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
        f.write_str("any valid JSON value")
    }

    fn visit_bool<E>(self, v: bool) -> Result<serde_json::Value, E> {
        Ok(serde_json::Value::Bool(v))
    }

    fn visit_i64<E>(self, v: i64) -> Result<serde_json::Value, E> {
        Ok(serde_json::Value::Number(v.into()))
    }

    fn visit_u64<E>(self, v: u64) -> Result<serde_json::Value, E> {
        Ok(serde_json::Value::Number(v.into()))
    }

    fn visit_f64<E>(self, v: f64) -> Result<serde_json::Value, E> {
        Ok(serde_json::Number::from_f64(v)
            .map_or(serde_json::Value::Null, serde_json::Value::Number))
    }

    fn visit_str<E>(self, v: &str) -> Result<serde_json::Value, E> {
        Ok(serde_json::Value::String(v.to_string()))
    }

    fn visit_string<E>(self, v: String) -> Result<serde_json::Value, E> {
        Ok(serde_json::Value::String(v))
    }

    fn visit_unit<E>(self) -> Result<serde_json::Value, E> {
        Ok(serde_json::Value::Null)
    }

    fn visit_none<E>(self) -> Result<serde_json::Value, E> {
        Ok(serde_json::Value::Null)
    }

    fn visit_some<D: Deserializer<'de>>(self, d: D) -> Result<serde_json::Value, D::Error> {
        serde::de::DeserializeSeed::deserialize(self, d)
    }

    fn visit_seq<A: serde::de::SeqAccess<'de>>(
        self,
        mut seq: A,
    ) -> Result<serde_json::Value, A::Error> {
        let mut out = Vec::new();
        while let Some(v) = seq.next_element_seed(ValueSeed {
            place: Place::Index(&self.place, out.len()),
            duplicate: self.duplicate,
        })? {
            out.push(v);
        }
        Ok(serde_json::Value::Array(out))
    }

    fn visit_map<A: serde::de::MapAccess<'de>>(
        self,
        mut map: A,
    ) -> Result<serde_json::Value, A::Error> {
        let mut out = serde_json::Map::new();
        while let Some(key) = map.next_key::<String>()? {
            let value = map.next_value_seed(ValueSeed {
                place: Place::Key(&self.place, &key),
                duplicate: self.duplicate,
            })?;
            if out.contains_key(&key) {
                let within = match self.place {
                    Place::Root => "the request".to_string(),
                    p => p.to_string(),
                };
                *self.duplicate.borrow_mut() = Some(format!(
                    "key {key:?} is given twice in {within}: give each key once (JSON readers disagree on which one counts)"
                ));
                return Err(serde::de::Error::custom("duplicate key"));
            }
            out.insert(key, value);
        }
        Ok(serde_json::Value::Object(out))
    }
}
