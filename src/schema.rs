//! What every stage's request may hold: names, types, ranges, defaults and a line of
//! help, from the parameter types themselves (issue 18 §1). The `schema` stage returns
//! it as JSON; the page builds its controls, validation and defaults from it and the
//! key tables of `docs/api.md`, `docs/options.md` and `docs/agents.md` are generated
//! from it (`tests/schema.rs`).
//!
//! One declaration per parameter (issue 28 §1): a parameter type is written with
//! [`params!`], one line per field — its name, type, default, range ([`Shape`], with
//! the [`Num`] / [`Int`] constant beside the type) and help — and the macro gives the
//! struct, its `Default`, its `validate` (each field checked against its range, in
//! declaration order), its key table (`KEYS`) and its [`Describe`] impl. Defaults are
//! read from the `Default` so made ([`fields_of`]), never written twice. The macro is
//! hand-written and the keys are constant tables ([`Key`]), data rather than code
//! (schemars cost 37 KB of gzipped wasm), so the schema costs little wasm.

use serde::Serialize;
use serde_json::Value;

use crate::error::{Error, Result};

/// A parameter type of a request, described field by field.
pub trait Describe {
    /// The name under which the schema lists the type (`"AgentParams"`).
    const NAME: &'static str;
    /// One sentence on what the type is.
    fn help() -> &'static str;
    /// Its fields, in declaration order.
    fn fields() -> Vec<Field>;
}

/// One key of a request or of a parameter object, as a constant: everything but its
/// default, which [`fill`] adds from the type's `Default`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Key {
    pub name: &'static str,
    /// One plain sentence: what the key does, and where in the paper it applies.
    pub help: &'static str,
    pub shape: Shape,
    /// Whether the request must give the key.
    pub required: bool,
}

impl Key {
    /// A key the request may leave out.
    pub const fn new(name: &'static str, shape: Shape, help: &'static str) -> Key {
        Key {
            name,
            help,
            shape,
            required: false,
        }
    }

    /// A key the request must give.
    pub const fn required(name: &'static str, shape: Shape, help: &'static str) -> Key {
        Key {
            name,
            help,
            shape,
            required: true,
        }
    }
}

/// One key with its default.
#[derive(Clone, Debug, PartialEq)]
pub struct Field {
    pub name: &'static str,
    pub help: &'static str,
    pub shape: Shape,
    /// The value used when the key is absent (or null); null when there is none.
    pub default: Value,
    /// Whether the request must give the key.
    pub required: bool,
}

/// The type and range of a value. Constant, so that key tables are data.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    Bool,
    Int(Int),
    Num(Num),
    Text,
    /// One of these strings: (value, one line of help).
    Choice(&'static [(&'static str, &'static str)]),
    /// A cell `[row, col]`.
    Cell,
    /// A list of values of one shape, with at most `max_len` of them.
    List(&'static Shape, Option<usize>),
    /// An object described by the [`Describe`] type of this name.
    Object(&'static str),
    /// A value of any one of these shapes.
    OneOf(&'static [Shape]),
    /// Any JSON value (checked by the stage).
    Any,
}

/// A closed or open range of floats; an infinite end is unbounded. Values must be
/// finite. `allowed` is the range in the words of the error message.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Num {
    pub min: f64,
    pub max: f64,
    pub min_open: bool,
    pub max_open: bool,
    pub allowed: &'static str,
}

impl Num {
    /// Whether `v` is finite and in the range.
    pub fn contains(&self, v: f64) -> bool {
        v.is_finite()
            && (if self.min_open {
                v > self.min
            } else {
                v >= self.min
            })
            && (if self.max_open {
                v < self.max
            } else {
                v <= self.max
            })
    }

    /// `v`, or the error "parameter {name} = {v} is out of range: {allowed}".
    #[inline(never)]
    pub fn check(&self, name: &'static str, v: f64) -> Result<f64> {
        if self.contains(v) {
            Ok(v)
        } else {
            Err(Error::param_f64(name, v, self.allowed))
        }
    }

    pub const fn shape(self) -> Shape {
        Shape::Num(self)
    }
}

/// An inclusive range of integers. `allowed` is the range in the words of the error
/// message; `None` says "must be between {min} and {max}".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Int {
    pub min: i64,
    pub max: u64,
    pub allowed: Option<&'static str>,
}

impl Int {
    /// `min..=max`, refused as "must be between {min} and {max}".
    pub const fn between(min: i64, max: u64) -> Int {
        Int {
            min,
            max,
            allowed: None,
        }
    }

    /// `min..=max`, refused with `allowed`.
    pub const fn worded(min: i64, max: u64, allowed: &'static str) -> Int {
        Int {
            min,
            max,
            allowed: Some(allowed),
        }
    }

    pub fn contains(&self, v: u64) -> bool {
        (self.min <= 0 || v >= self.min as u64) && v <= self.max
    }

    /// `v`, or the error "parameter {name} = {v} is out of range: {allowed}".
    pub fn check<T: Into<u64> + Copy>(&self, name: &'static str, v: T) -> Result<T> {
        self.check_u64(name, v.into()).map(|_| v)
    }

    /// [`Int::check`] for a `usize` (a count held as `usize`, read as `u32`).
    pub fn check_usize(&self, name: &'static str, v: usize) -> Result<usize> {
        self.check_u64(name, v as u64).map(|_| v)
    }

    #[inline(never)]
    fn check_u64(&self, name: &'static str, v: u64) -> Result<()> {
        if self.contains(v) {
            Ok(())
        } else {
            Err(Error::param(name, v, self.allowed_text()))
        }
    }

    /// The range in the words of the error message.
    pub fn allowed_text(&self) -> String {
        match self.allowed {
            Some(a) => a.to_string(),
            None => format!("must be between {} and {}", self.min, self.max),
        }
    }

    pub const fn shape(self) -> Shape {
        Shape::Int(self)
    }
}

/// A type declared with [`params!`]: its key table, besides [`Describe`]. A request
/// reads such a type as one object-valued key (`"agent": {…}`) or, where its keys are
/// top-level keys of the request (`repetitions`, `window`), field by field
/// (`api::request::Flat`).
pub trait Params: Describe + Default + Serialize + crate::de::FromJson {
    /// The keys of the type's fields, in declaration order.
    const KEYS: &'static [Key];

    /// The type read field by field from `src` (those of `only`, or all): each key
    /// parsed as its field's [`Param::Read`], absent ones at their default. Not checked.
    fn take_fields<S: Source>(src: &mut S, only: Option<&[&str]>) -> Result<Self>;
}

/// Reads `key` from `src` into `slot` when `only` (None: every key) holds it and the
/// request gives it ([`Params::take_fields`]: one shared function per field type).
#[doc(hidden)]
#[inline(never)]
pub fn take_field<P: Param, S: Source>(
    src: &mut S,
    only: Option<&[&str]>,
    key: &'static str,
    slot: &mut P,
) -> Result<()> {
    if only.is_none_or(|o| o.contains(&key)) {
        if let Some(v) = src.field::<P::Read>(key)? {
            *slot = P::from_read(v);
        }
    }
    Ok(())
}

/// Where [`Params::take_fields`] reads keys from (a request: `api::request`).
pub trait Source {
    /// The value of `key` parsed as `T`, `None` when absent (or null); a refusal names
    /// the key.
    fn field<T: crate::de::FromJson>(&mut self, key: &'static str) -> Result<Option<T>>;
}

/// A field of a [`params!`] type, checked against its key's shape: a number against its
/// [`Num`], a count against its [`Int`], a nested parameter type by its own `validate`;
/// anything else (a switch, a choice, which its reader already held to its values) passes.
pub trait Param: Sized {
    /// The type a request gives the value as (a count held as `usize` is read as a
    /// `u32`, as `crate::de::u32_usize` reads it in objects).
    type Read: crate::de::FromJson;

    /// The value from what the request gave.
    fn from_read(r: Self::Read) -> Self;

    /// `Ok` when the value is in `shape`'s range, else the error naming `name`.
    fn check(&self, shape: &Shape, name: &'static str) -> Result<()> {
        let _ = (shape, name);
        Ok(())
    }
}

/// [`Param`] for a type read as itself and held to its values by its reader (a choice,
/// a switch; `crate::de::choices!` gives a choice's).
#[macro_export]
macro_rules! plain_param {
    ($($t:ty),* $(,)?) => {
        $(
            impl $crate::schema::Param for $t {
                type Read = $t;
                fn from_read(r: $t) -> $t {
                    r
                }
            }
        )*
    };
}
pub use crate::plain_param;

plain_param!(bool);

impl Param for f64 {
    type Read = f64;
    fn from_read(r: f64) -> f64 {
        r
    }

    fn check(&self, shape: &Shape, name: &'static str) -> Result<()> {
        match shape {
            Shape::Num(n) => n.check(name, *self).map(drop),
            _ => Ok(()),
        }
    }
}

impl Param for u32 {
    type Read = u32;
    fn from_read(r: u32) -> u32 {
        r
    }

    fn check(&self, shape: &Shape, name: &'static str) -> Result<()> {
        match shape {
            Shape::Int(i) => i.check(name, *self).map(drop),
            _ => Ok(()),
        }
    }
}

impl Param for u64 {
    type Read = u64;
    fn from_read(r: u64) -> u64 {
        r
    }

    fn check(&self, shape: &Shape, name: &'static str) -> Result<()> {
        match shape {
            Shape::Int(i) => i.check(name, *self).map(drop),
            _ => Ok(()),
        }
    }
}

impl Param for usize {
    type Read = u32;
    fn from_read(r: u32) -> usize {
        r as usize
    }

    fn check(&self, shape: &Shape, name: &'static str) -> Result<()> {
        match shape {
            Shape::Int(i) => i.check_usize(name, *self).map(drop),
            _ => Ok(()),
        }
    }
}

/// Declares a parameter type once: per field, one line
/// `name: Type = default, shape, "help";` (doc comments and `#[serde(…)]` above it go
/// to the field). It gives
/// - the struct (`Clone, Copy, Debug, PartialEq`, serde with unknown fields refused
///   and absent ones at their default) and its [`crate::de::FromJson`] reader, which
///   reads it as serde does (the request path's reader; serde's is the tests' plain
///   reference),
/// - `Default`, from the defaults,
/// - `KEYS`, the schema's key table, and the [`Describe`] impl (`NAME` is the type's
///   name),
/// - `validate`: every field checked against its shape in declaration order ([`Param`];
///   an error names the field as `errors` + its name, e.g. `agent.alpha`), then the
///   type's own cross-field check `also`, if it has one,
/// - the [`Param`] impl that lets another type hold it as a field.
///
/// ```
/// # use options_playground::schema::{Int, Describe};
/// # mod m { use options_playground::schema::Int;
/// pub const TRIES: Int = Int::between(1, 9);
/// options_playground::schema::params! {
///     /// How often to try.
///     pub struct Tries {
///         help: "How often to try.",
///         errors: "tries.",
///     }
///     /// Attempts, 1..=9.
///     count: u32 = 3, TRIES.shape(), "Attempts before giving up.";
/// }
/// # }
/// let t = m::Tries::default();
/// assert_eq!(t.count, 3);
/// assert_eq!(m::Tries::KEYS[0].name, "count");
/// assert_eq!(
///     m::Tries { count: 10 }.validate().unwrap_err().message(),
///     "parameter tries.count = 10 is out of range: must be between 1 and 9"
/// );
/// ```
#[macro_export]
macro_rules! params {
    (
        $(#[$meta:meta])*
        $vis:vis struct $name:ident {
            help: $help:literal,
            errors: $prefix:literal,
            $(also: $also:path,)?
        }
        $(
            $(#[$fmeta:meta])*
            $field:ident : $ty:ty = $default:expr, $shape:expr, $khelp:literal;
        )*
    ) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
        #[serde(deny_unknown_fields, default)]
        $vis struct $name {
            $( $(#[$fmeta])* pub $field: $ty, )*
        }

        impl Default for $name {
            fn default() -> Self {
                $name { $( $field: $default, )* }
            }
        }

        impl $name {
            /// The keys of the type's fields, in declaration order.
            pub const KEYS: &'static [$crate::schema::Key] = &[
                $( $crate::schema::Key::new(stringify!($field), $shape, $khelp), )*
            ];

            /// Checks every field against its range, in declaration order, then the
            /// checks across fields.
            #[inline(never)]
            pub fn validate(&self) -> $crate::error::Result<()> {
                // Each field against its key's shape, read from `KEYS` (one per field).
                if let [$( $field ),*] = Self::KEYS {
                    $(
                        $crate::schema::Param::check(
                            &self.$field,
                            &$field.shape,
                            concat!($prefix, stringify!($field)),
                        )?;
                    )*
                }
                $( $also(self)?; )?
                Ok(())
            }
        }

        impl $crate::schema::Describe for $name {
            const NAME: &'static str = stringify!($name);

            fn help() -> &'static str {
                $help
            }

            fn fields() -> Vec<$crate::schema::Field> {
                $crate::schema::fields_of::<Self>(Self::KEYS)
            }
        }

        impl $crate::schema::Params for $name {
            const KEYS: &'static [$crate::schema::Key] = $name::KEYS;

            fn take_fields<S: $crate::schema::Source>(
                src: &mut S,
                only: Option<&[&str]>,
            ) -> $crate::error::Result<Self> {
                let mut p = Self::default();
                $( $crate::schema::take_field(src, only, stringify!($field), &mut p.$field)?; )*
                Ok(p)
            }
        }

        impl $crate::de::FromJson for $name {
            fn from_json(v: $crate::de::Value) -> $crate::de::Read<$name> {
                // The fields read from `v` (`de::read_struct`'s `raw`).
                #[inline(never)]
                fn raw(v: $crate::de::Value) -> $crate::de::Read<$name> {
                const NAMES: &[&str] = &[$(stringify!($field)),*];
                let mut p = <$name as Default>::default();
                $crate::de::fields(v, concat!("struct ", stringify!($name)), NAMES, &mut [
                    $( &mut $crate::de::ParamSlot(&mut p.$field) as &mut dyn $crate::de::Slot, )*
                ])?;
                Ok(p)
                }
                $crate::de::read_struct(v, raw)
            }
        }

        impl $crate::schema::Param for $name {
            type Read = $name;
            fn from_read(r: $name) -> $name {
                r
            }

            fn check(&self, _: &$crate::schema::Shape, _: &'static str) -> $crate::error::Result<()> {
                self.validate()
            }
        }
    };
}
pub use params;

/// The largest `u32`, the limit of counts read as `u32`.
pub const U32_MAX: u64 = u32::MAX as u64;

impl Field {
    /// `key` with the default `default` (null: none).
    pub fn of(key: &Key, default: Value) -> Field {
        Field {
            name: key.name,
            help: key.help,
            shape: key.shape,
            default,
            required: key.required,
        }
    }
}

/// `keys` with their defaults: the entry of `defaults` of each key's name (null where
/// there is none; `tests/schema.rs` checks that every key of a type has one).
#[inline(never)]
pub fn fill(keys: &[Key], defaults: &Value) -> Vec<Field> {
    keys.iter()
        .map(|k| Field::of(k, defaults.get(k.name).cloned().unwrap_or(Value::Null)))
        .collect()
}

/// `keys` with the defaults of `T`: its `Default`, serialised.
pub fn fields_of<T: Serialize + Default>(keys: &[Key]) -> Vec<Field> {
    fill(
        keys,
        &serde_json::to_value(T::default()).unwrap_or(Value::Null),
    )
}

/// An object of these keys (a function, not `json!`: the schema's code stays small in
/// wasm).
#[inline(never)]
pub fn obj(pairs: Vec<(&'static str, Value)>) -> Value {
    // Inserted one by one: collecting a map sorts first, which costs 6 KB of wasm.
    let mut m = serde_json::Map::new();
    for (k, v) in pairs {
        m.insert(k.to_string(), v);
    }
    Value::Object(m)
}

#[inline(never)]
fn text(s: &str) -> Value {
    Value::String(s.to_string())
}

/// A finite end of a range as a number, an infinite one as null.
#[inline(never)]
fn end(x: f64) -> Value {
    serde_json::Number::from_f64(x).map_or(Value::Null, Value::Number)
}

impl Shape {
    /// The shape as the schema writes it: `{"kind": …, …}`.
    pub fn to_json(&self) -> Value {
        let kind = |k: &str| ("kind", text(k));
        obj(match self {
            Shape::Bool => vec![kind("bool")],
            Shape::Int(i) => vec![
                kind("int"),
                ("min", Value::from(i.min)),
                ("max", Value::from(i.max)),
            ],
            Shape::Num(n) => vec![
                kind("number"),
                ("min", end(n.min)),
                ("max", end(n.max)),
                ("min_open", Value::Bool(n.min_open)),
                ("max_open", Value::Bool(n.max_open)),
            ],
            Shape::Text => vec![kind("text")],
            Shape::Choice(values) => vec![
                kind("choice"),
                (
                    "values",
                    Value::Array(
                        values
                            .iter()
                            .map(|(v, h)| obj(vec![("value", text(v)), ("help", text(h))]))
                            .collect(),
                    ),
                ),
            ],
            Shape::Cell => vec![kind("cell")],
            Shape::List(of, max_len) => vec![
                kind("list"),
                ("of", of.to_json()),
                (
                    "max_len",
                    max_len.map_or(Value::Null, |n| Value::from(n as u64)),
                ),
            ],
            Shape::Object(name) => vec![kind("object"), ("type", text(name))],
            Shape::OneOf(shapes) => vec![
                kind("one_of"),
                (
                    "shapes",
                    Value::Array(shapes.iter().map(Shape::to_json).collect()),
                ),
            ],
            Shape::Any => vec![kind("any")],
        })
    }
}

/// Fields as the schema writes them, in order (the keys of each field come out
/// sorted: serde_json's maps are).
pub fn fields_json(fields: &[Field]) -> Value {
    Value::Array(
        fields
            .iter()
            .map(|f| {
                obj(vec![
                    ("name", text(f.name)),
                    ("help", text(f.help)),
                    ("default", f.default.clone()),
                    ("required", Value::Bool(f.required)),
                    ("shape", f.shape.to_json()),
                ])
            })
            .collect(),
    )
}

/// A type as the schema writes it: `{"help", "fields"}`.
#[inline(never)]
pub fn described(help: &'static str, fields: Vec<Field>) -> Value {
    obj(vec![("help", text(help)), ("fields", fields_json(&fields))])
}

/// A [`Describe`] type as the schema writes it, with its name.
pub fn type_json<T: Describe>() -> (&'static str, Value) {
    (T::NAME, described(T::help(), T::fields()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_check_their_ends() {
        let a = Num {
            min: 0.0,
            max: 1.0,
            min_open: true,
            max_open: false,
            allowed: "must be in (0, 1]",
        };
        assert!(!a.contains(0.0) && a.contains(1.0) && a.contains(1e-300));
        assert!(!a.contains(f64::NAN) && !a.contains(1.0000000000000002));
        assert_eq!(
            a.check("alpha", 2.0).unwrap_err().message(),
            "parameter alpha = 2 is out of range: must be in (0, 1]"
        );
        let unbounded = Num {
            min: 0.0,
            max: f64::INFINITY,
            min_open: true,
            max_open: true,
            allowed: "> 0",
        };
        assert!(unbounded.contains(1e300) && !unbounded.contains(f64::INFINITY));
        assert_eq!(unbounded.shape().to_json()["max"], Value::Null);
        let i = Int::between(1, 10);
        assert!(!i.contains(0) && i.contains(1) && i.contains(10) && !i.contains(11));
        assert_eq!(
            i.check("k", 11u32).unwrap_err().message(),
            "parameter k = 11 is out of range: must be between 1 and 10"
        );
        assert!(Int::between(0, 3).contains(0));
    }
}
