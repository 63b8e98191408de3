//! Typed requests. Each stage's request is a struct declared once, with `request!`:
//! every field beside the schema [`Key`] it is read from and the reader that parses
//! it. From that one declaration come
//! - the struct the stage works on,
//! - its reader ([`Request::read`]): the keys in declaration order, each parsed into
//!   the field's type by [`FromJson`] (a refusal names the place, `agent.cap: …`; the
//!   messages are serde's, which the tests compare it with), and any
//!   key the struct does not declare refused,
//! - its keys with their defaults ([`Request::fields`]), which the `schema` stage
//!   returns and the page and the docs' key tables are built from. A key's default is
//!   what its reader falls back to: `T::default()` for [`key`], the type's own defaults
//!   for the keys of a parameter type read at the top level ([`Flat`]), and for an
//!   optional key the one [`Read::or`] names beside it.
//!
//! So a key cannot be read without being described, nor described without being read,
//! and no key has a default written anywhere but beside its reader or in its type.
//!
//! The request as a whole is not `#[derive(Deserialize)]`; each key's value is read
//! by [`FromJson`] (`src/de`: serde's messages without serde's code; the parameter
//! types also derive `Deserialize`, the tests' reference, row 128). `docs/decisions.md`
//! row 41 says why not the whole request: serde's
//! `deny_unknown_fields` does not combine with `flatten`, and the world's keys are
//! shared by eleven stages; serde's messages on a `Value` name no key; and deriving
//! the world's and `train`'s requests alone added 2.7 KB of gzipped wasm to the page's
//! module, more than every stage's request declared here costs (1.9 KB).

use serde::Serialize;
use serde_json::{Map, Value};

use super::finish;
use crate::de::FromJson;
use crate::error::Result;
use crate::schema::{self, Key, Params};

/// A stage's request, or a group of its keys (the world's).
pub trait Request: Sized {
    /// Appends the keys, in reading order, with their defaults to `out`.
    fn add_fields(out: &mut Vec<schema::Field>);

    /// The keys, in reading order, with their defaults.
    fn fields() -> Vec<schema::Field> {
        let mut out = Vec::new();
        Self::add_fields(&mut out);
        out
    }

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
    /// The keys it reads, with their defaults, appended to `out`.
    fn fields(&self, out: &mut Vec<schema::Field>);
    /// Reads and removes them.
    fn read(&self, req: &mut Map<String, Value>) -> Result<T>;
}

/// A field read from one key by `read`, with the default the schema shows for it.
pub struct Read<T> {
    key: Described,
    read: fn(&mut Map<String, Value>, &str) -> Result<T>,
}

/// A key and the default the schema shows for it.
#[derive(Clone, Copy)]
pub struct Described {
    key: &'static Key,
    default: fn() -> Value,
}

impl Described {
    /// Appends the key with its default to `out` (one shared function, so that each
    /// request's field list costs a call per key).
    #[inline(never)]
    fn push(&self, out: &mut Vec<schema::Field>) {
        out.push(schema::Field::of(self.key, (self.default)()));
    }
}

/// The field of `key`, parsed as `T`; absent or null gives `T::default()`, which is
/// the key's default in the schema.
pub const fn key<T: FromJson + Default + Serialize>(key: &'static Key) -> Read<T> {
    Read {
        key: Described {
            key,
            default: default_json::<T>,
        },
        read: super::take::<T>,
    }
}

/// The field of `key`, parsed as `T` if given: absent or null gives `None`, and the
/// stage decides (the schema shows no default unless [`Read::or`] gives one).
pub const fn opt<T: FromJson>(key: &'static Key) -> Read<Option<T>> {
    with(key, super::take_opt::<T>)
}

/// The field of `key`, read by `read` (`raw`, `take_seed`); no default unless
/// [`Read::or`] gives one.
pub const fn with<T>(
    key: &'static Key,
    read: fn(&mut Map<String, Value>, &str) -> Result<T>,
) -> Read<T> {
    Read {
        key: Described { key, default: null },
        read,
    }
}

impl<T> Read<T> {
    /// The same reader, with `default` as the key's default in the schema: what the
    /// stage uses when the key is absent.
    pub const fn or(self, default: fn() -> Value) -> Read<T> {
        Read {
            key: Described {
                key: self.key.key,
                default,
            },
            read: self.read,
        }
    }
}

fn null() -> Value {
    Value::Null
}

/// `T::default()` as the schema shows it.
pub fn default_json<T: Default + Serialize>() -> Value {
    serde_json::to_value(T::default()).unwrap_or(Value::Null)
}

impl<T> Field<T> for Read<T> {
    fn fields(&self, out: &mut Vec<schema::Field>) {
        self.key.push(out);
    }

    #[inline(never)]
    fn read(&self, req: &mut Map<String, Value>) -> Result<T> {
        (self.read)(req, self.key.key.name)
    }
}

/// A field that is itself a [`Request`]: a group of keys (the world's). A big group
/// is held boxed (`Box<World>`), so that building the request moves a pointer.
pub struct Group;

impl<T: Request> Field<Box<T>> for Group {
    fn fields(&self, out: &mut Vec<schema::Field>) {
        T::add_fields(out);
    }

    fn read(&self, req: &mut Map<String, Value>) -> Result<Box<T>> {
        T::take(req).map(Box::new)
    }
}

/// A field that is a parameter type ([`Params`]) whose keys are top-level keys of the
/// request: all of them ([`Flat::ALL`]) or those named ([`Flat::only`], e.g. DBSCAN's
/// three of [`crate::options::LearnParams`]). Each key is read as [`opt`] reads it,
/// in declaration order; absent or null keys keep the type's defaults. The type's
/// `validate` is the stage's to call.
pub struct Flat(Option<&'static [&'static str]>);

impl Flat {
    /// Every key of the type.
    pub const ALL: Flat = Flat(None);

    /// The keys of the type named in `names` (the others keep their defaults).
    pub const fn only(names: &'static [&'static str]) -> Flat {
        Flat(Some(names))
    }

    /// The fields of `keys` this reads, with their entries of `defaults`.
    #[inline(never)]
    fn fields_of(&self, keys: &'static [Key], defaults: &Value, out: &mut Vec<schema::Field>) {
        for k in keys {
            if self.0.is_none_or(|names| names.contains(&k.name)) {
                let default = defaults.get(k.name).cloned().unwrap_or(Value::Null);
                out.push(schema::Field::of(k, default));
            }
        }
    }
}

impl<T: Params> Field<T> for Flat {
    fn fields(&self, out: &mut Vec<schema::Field>) {
        self.fields_of(T::KEYS, &default_json::<T>(), out);
    }

    fn read(&self, req: &mut Map<String, Value>) -> Result<T> {
        T::take_fields(req, self.0)
    }
}

/// A request as the source of a parameter type's top-level keys.
impl schema::Source for Map<String, Value> {
    fn field<T: FromJson>(&mut self, key: &'static str) -> Result<Option<T>> {
        super::take_opt(self, key)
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
/// key, the reader a [`Field`] of `Type` ([`key`]`(&KEY)`, [`opt`], [`with`],
/// [`Group`], [`Flat`]). A field may carry `#[cfg(…)]`, which applies to its key too.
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
            fn add_fields(out: &mut Vec<$crate::schema::Field>) {
                let _ = &out;
                $(
                    $(#[cfg($cfg)])?
                    $crate::api::request::Field::<$ty>::fields(&$reader, out);
                )*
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
            a: u32 = key(&A),
            b: Option<String> = opt(&B),
        }
    }

    request! {
        #[derive(Debug)]
        struct Outer {
            two: Box<Two> = Group,
            c: Value = with(&C, raw),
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
        let names: Vec<&str> = Outer::fields().iter().map(|f| f.name).collect();
        assert_eq!(names, ["a", "b", "c"]);
        let defaults: Vec<Value> = Outer::fields().into_iter().map(|f| f.default).collect();
        assert_eq!(defaults, [json!(0), Value::Null, Value::Null]);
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
