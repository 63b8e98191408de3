//! Typed requests. Each stage's request is a struct declared once, with `request!`:
//! every field beside the schema [`Key`] it is read from and the reader that parses
//! it. From that one declaration come
//! - the struct the stage works on,
//! - its reader ([`Request::read`]): the keys in declaration order, each parsed by
//!   serde into the field's type (a refusal names the place, `agent.cap: …`), and any
//!   key the struct does not declare refused,
//! - its key tables ([`Request::tables`]), which the `schema` stage returns and the
//!   page and the docs' key tables are built from.
//!
//! So a key cannot be read without being described, nor described without being read.
//!
//! The request as a whole is not `#[derive(Deserialize)]`; each key's value is
//! (the parameter types derive it). `docs/decisions.md` row 41 says why: serde's
//! `deny_unknown_fields` does not combine with `flatten`, and the world's keys are
//! shared by eleven stages; serde's messages on a `Value` name no key; and deriving
//! the world's and `train`'s requests alone added 2.7 KB of gzipped wasm to the page's
//! module, more than every stage's request declared here costs (1.9 KB).

use serde_json::{Map, Value};

use super::finish;
use crate::error::Result;
use crate::schema::Key;

/// A stage's request, or a group of its keys (the world's).
pub trait Request: Sized {
    /// The keys, in reading order, as tables (one per key or group).
    fn tables() -> Vec<&'static [Key]>;

    /// Reads and removes the declared keys from `req`, leaving any other.
    fn take(req: &mut Map<String, Value>) -> Result<Self>;

    /// Reads a whole request of `stage`: its keys, then no key left.
    fn read(mut req: Map<String, Value>, stage: &str) -> Result<Self> {
        let r = Self::take(&mut req)?;
        finish(req, stage)?;
        Ok(r)
    }
}

/// How one field of a request is read.
pub trait Field<T> {
    /// The keys it reads.
    fn keys(&self) -> Keys;
    /// Reads and removes them.
    fn read(&self, req: &mut Map<String, Value>) -> Result<T>;
}

/// The keys of one field: one key, or a group's tables.
#[derive(Clone, Copy)]
pub enum Keys {
    One(&'static Key),
    Group(fn() -> Vec<&'static [Key]>),
}

/// The tables of a request's fields, collected by [`request!`] (one shared function,
/// so that each request costs a call per field).
#[doc(hidden)]
#[derive(Default)]
pub struct Tables(pub Vec<&'static [Key]>);

impl Tables {
    #[inline(never)]
    pub fn add(&mut self, keys: Keys) {
        match keys {
            Keys::One(k) => self.0.push(std::slice::from_ref(k)),
            Keys::Group(tables) => self.0.extend(tables()),
        }
    }
}

/// A field read from one key by `read` (one of `take`, `take_opt`, [`raw`],
/// `take_seed`).
pub struct Read<T> {
    key: &'static Key,
    read: fn(&mut Map<String, Value>, &str) -> Result<T>,
}

/// The field of `key`, read by `read`.
pub const fn key<T>(
    key: &'static Key,
    read: fn(&mut Map<String, Value>, &str) -> Result<T>,
) -> Read<T> {
    Read { key, read }
}

impl<T> Field<T> for Read<T> {
    fn keys(&self) -> Keys {
        Keys::One(self.key)
    }

    #[inline(never)]
    fn read(&self, req: &mut Map<String, Value>) -> Result<T> {
        (self.read)(req, self.key.name)
    }
}

/// A field that is itself a [`Request`]: a group of keys (the world's). A big group
/// is held boxed (`Box<World>`), so that building the request moves a pointer.
pub struct Group;

impl<T: Request> Field<Box<T>> for Group {
    fn keys(&self) -> Keys {
        Keys::Group(T::tables)
    }

    fn read(&self, req: &mut Map<String, Value>) -> Result<Box<T>> {
        T::take(req).map(Box::new)
    }
}

/// The readers of one typed key: `take` (absent or null gives `T::default()`) and
/// `take_opt` (absent or null gives `None`).
pub(crate) use super::{take, take_opt};

/// Removes `key` as it is (absent gives null), for a value the stage parses itself
/// because its meaning depends on other keys (a set's cells need the world, given
/// demonstrations exclude plan and demos).
pub fn raw(req: &mut Map<String, Value>, key: &str) -> Result<Value> {
    Ok(super::remove(req, key).unwrap_or(Value::Null))
}

/// Declares a request struct and its [`Request`] impl: `field: Type = reader` per
/// key, the reader a [`Field`] of `Type` ([`key`]`(&KEY, take)`, [`Group`]). A field
/// may carry `#[cfg(…)]`, which applies to its key too.
macro_rules! request {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident {
            $( $(#[cfg($cfg:meta)])? $field:ident : $ty:ty = $reader:expr ),* $(,)?
        }
    ) => {
        $(#[$meta])*
        $vis struct $name {
            $( $(#[cfg($cfg)])? pub $field: $ty, )*
        }

        impl $crate::api::request::Request for $name {
            fn tables() -> Vec<&'static [$crate::schema::Key]> {
                #[allow(unused_mut)]
                let mut tables = $crate::api::request::Tables::default();
                $(
                    $(#[cfg($cfg)])?
                    tables.add($crate::api::request::Field::<$ty>::keys(&$reader));
                )*
                tables.0
            }

            fn take(
                req: &mut serde_json::Map<String, serde_json::Value>,
            ) -> $crate::error::Result<Self> {
                let _ = &req;
                Ok($name {
                    $( $(#[cfg($cfg)])? $field: $crate::api::request::Field::<$ty>::read(&$reader, req)?, )*
                })
            }
        }
    };
}
pub(crate) use request;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::schema::{Int, Shape};
    use serde_json::json;

    const A: Key = Key::new("a", Int::between(0, 9).shape(), "An integer.");
    const B: Key = Key::new("b", Shape::Text, "A text.");

    request! {
        #[derive(Debug)]
        struct Two {
            a: u32 = key(&A, take),
            b: Option<String> = key(&B, take_opt),
        }
    }

    request! {
        #[derive(Debug)]
        struct Outer {
            two: Box<Two> = Group,
            c: Value = key(&C, raw),
        }
    }

    const C: Key = Key::new("c", Shape::Any, "Anything.");

    fn map(v: Value) -> Map<String, Value> {
        match v {
            Value::Object(m) => m,
            _ => unreachable!(),
        }
    }

    #[test]
    fn the_declaration_gives_the_reader_and_the_tables() {
        let r = Outer::read(map(json!({"a": 3, "c": [1]})), "outer").unwrap();
        assert_eq!((r.two.a, r.two.b, r.c), (3, None, json!([1])));
        let r = Outer::read(map(json!({"b": "x"})), "outer").unwrap();
        assert_eq!(
            (r.two.a, r.two.b.as_deref(), r.c),
            (0, Some("x"), Value::Null)
        );
        let names: Vec<&str> = Outer::tables()
            .iter()
            .flat_map(|t| t.iter().map(|k| k.name))
            .collect();
        assert_eq!(names, ["a", "b", "c"]);
    }

    #[test]
    fn an_undeclared_key_and_a_bad_value_are_refused_with_their_names() {
        let e = Outer::read(map(json!({"a": 1, "d": 2})), "outer").unwrap_err();
        assert_eq!(e.message(), "unknown key \"d\" in the outer request");
        let e = Outer::read(map(json!({"a": "x"})), "outer").unwrap_err();
        assert!(
            e.message().starts_with("a: invalid type: string \"x\""),
            "{}",
            e.message()
        );
        // Keys are read in declaration order: the first bad one is named.
        let e = Outer::read(map(json!({"b": 5, "a": "x"})), "outer").unwrap_err();
        assert!(e.message().starts_with("a: "), "{}", e.message());
    }
}
