//! How a request's values are read into typed values (the JSON text itself is read by
//! [`crate::json`] into a [`Value`] tree): [`FromJson`], a small hand-written reader
//! that says what serde's derived `Deserialize` would say, word for word, and where.
//!
//! serde is the plain version: every type read here also derives `Deserialize`, and the
//! tests at the bottom run both readers on mutated values of every type and compare the
//! values and the messages (serde's, placed as `api::parse_at_serde` places them). The
//! request path uses this reader because serde's generic machinery, instantiated once
//! per type, made up ≈ 18 KB of the page's first wasm module (brotli); this reader's
//! code is shared between types and small.
//!
//! A refusal ([`Fault`]) carries serde's message and the place inside the value
//! (`.field`, `[index]`, chained), by the rules serde's messages were placed by
//! (`api::parse_at_serde`'s culprit search): a struct's field and a list's element
//! are places; an unknown or missing field is the fault of the outermost object it is
//! found through; a pair (a tuple or `[T; 2]`) and a choice are places of their own,
//! not their parts; a struct given as the list of its fields (serde's derive takes
//! that too) is searched as the culprit search did ([`read_struct`]). Where a value holds several faults, the first met (in the
//! object's key order, then the list's) is reported.

use serde::de::DeserializeOwned;
use serde::Deserializer;
pub use serde_json::Value;
use serde_json::{Map, Number};

/// A count or size read from a request as a `u32` and held as `usize`. Reading it as
/// `usize` would accept 2^32 and more natively but not in wasm (32-bit `usize`), so the
/// same request would be refused with different messages; every limit a request meets
/// is far below 2^32. (serde's `deserialize_with`; [`FromJson`] reads such fields
/// through `schema::Param::Read`.)
pub(crate) fn u32_usize<'de, D: Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    <u32 as serde::Deserialize>::deserialize(d).map(|v| v as usize)
}

/// Why a value was refused: serde's message and the place inside the value (boxed:
/// a read value's `Result` stays the size of the value).
#[derive(Clone, Debug, PartialEq)]
pub struct Fault(Box<Why>);

/// A [`Fault`]'s parts.
#[derive(Clone, Debug, PartialEq)]
struct Why {
    place: String,
    message: String,
}

impl Fault {
    /// A refusal of the value itself.
    #[cold]
    #[inline(never)]
    pub fn new(message: impl Into<String>) -> Fault {
        Fault(Box::new(Why {
            place: String::new(),
            message: message.into(),
        }))
    }

    /// Where in the value: `.field`, `[index]`, chained; empty for the value itself.
    pub fn place(&self) -> &str {
        &self.0.place
    }

    /// serde's message.
    pub fn message(&self) -> &str {
        &self.0.message
    }

    /// The same refusal, inside field `key` of an object. An unknown or a missing
    /// field is the fault of the outermost object it is found through (serde's message
    /// names the field; the culprit search serde's messages were placed by stopped
    /// there), so it leaves its place here.
    #[cold]
    fn in_field(mut self, key: &str) -> Fault {
        let why = &mut *self.0;
        if why.message.starts_with("unknown field") || why.message.starts_with("missing field") {
            why.place.clear();
        } else {
            why.place.insert_str(0, &format!(".{key}"));
        }
        self
    }

    /// The same refusal, inside element `i` of a list.
    #[cold]
    fn in_element(mut self, i: usize) -> Fault {
        self.0.place.insert_str(0, &format!("[{i}]"));
        self
    }

    /// The same message, placed at the value that holds the part (a pair, a choice).
    fn here(mut self) -> Fault {
        self.0.place.clear();
        self
    }
}

/// A value read, or why not.
pub type Read<T> = Result<T, Fault>;

/// A type a request's value is read into (see the module's help).
pub trait FromJson: Sized {
    /// `v` as `Self`, or serde's refusal and its place.
    fn from_json(v: Value) -> Read<Self>;
}

/// What serde calls a value in its messages (`serde::de::Unexpected` of a `Value`, null
/// in serde_json's word).
fn unexpected(v: &Value) -> String {
    match v {
        Value::Null => "null".into(),
        Value::Bool(b) => format!("boolean `{b}`"),
        Value::Number(n) => number_text(n),
        Value::String(s) => format!("string {s:?}"),
        Value::Array(_) => "sequence".into(),
        Value::Object(_) => "map".into(),
    }
}

/// A number as serde_json's messages write it: an integer as it is, a float as
/// serde_json writes it (shortest round trip, `1.0`, `1e300`).
fn number_text(n: &Number) -> String {
    if n.is_f64() {
        format!("floating point `{n}`")
    } else {
        format!("integer `{n}`")
    }
}

/// serde's `invalid type` refusal of `v` where `expected` was wanted.
#[cold]
#[inline(never)]
pub fn invalid_type(v: &Value, expected: &str) -> Fault {
    Fault::new(format!(
        "invalid type: {}, expected {expected}",
        unexpected(v)
    ))
}

/// serde's `invalid value` refusal of the number `n`.
#[cold]
#[inline(never)]
fn invalid_number(n: &Number, expected: &str) -> Fault {
    Fault::new(format!(
        "invalid value: {}, expected {expected}",
        number_text(n)
    ))
}

/// serde's `invalid length` refusal.
#[cold]
#[inline(never)]
fn invalid_length(len: usize, expected: &str) -> Fault {
    Fault::new(format!("invalid length {len}, expected {expected}"))
}

/// serde's "one of" list of names: `a`, `a` or `b`, one of `a`, `b`, `c`.
fn one_of(names: &[&str]) -> String {
    match names {
        [a] => format!("`{a}`"),
        [a, b] => format!("`{a}` or `{b}`"),
        _ => {
            let all: Vec<String> = names.iter().map(|n| format!("`{n}`")).collect();
            format!("one of {}", all.join(", "))
        }
    }
}

/// serde's refusal of an unknown field.
#[cold]
#[inline(never)]
fn unknown_field(key: &str, names: &[&str]) -> Fault {
    Fault::new(if names.is_empty() {
        format!("unknown field `{key}`, there are no fields")
    } else {
        format!("unknown field `{key}`, expected {}", one_of(names))
    })
}

impl FromJson for Value {
    fn from_json(v: Value) -> Read<Value> {
        Ok(v)
    }
}

impl FromJson for bool {
    fn from_json(v: Value) -> Read<bool> {
        match v {
            Value::Bool(b) => Ok(b),
            _ => Err(invalid_type(&v, "a boolean")),
        }
    }
}

impl FromJson for String {
    fn from_json(v: Value) -> Read<String> {
        match v {
            Value::String(s) => Ok(s),
            _ => Err(invalid_type(&v, "a string")),
        }
    }
}

impl FromJson for Map<String, Value> {
    fn from_json(v: Value) -> Read<Self> {
        match v {
            Value::Object(m) => Ok(m),
            _ => Err(invalid_type(&v, "a map")),
        }
    }
}

/// An integer of a type whose values fit in an `i128` between `min` and `max`, as
/// serde's integer visitors read it (a float is refused, whatever its value).
#[inline(never)]
fn integer(v: &Value, min: i128, max: i128, name: &str) -> Read<i128> {
    let Value::Number(n) = v else {
        return Err(invalid_type(v, name));
    };
    let x = match (n.as_u64(), n.as_i64()) {
        (Some(u), _) => u as i128,
        (None, Some(i)) => i as i128,
        _ => return Err(invalid_type(v, name)),
    };
    if (min..=max).contains(&x) {
        Ok(x)
    } else {
        Err(invalid_number(n, name))
    }
}

macro_rules! integers {
    ($($t:ty),*) => {
        $(
            impl FromJson for $t {
                fn from_json(v: Value) -> Read<$t> {
                    integer(&v, <$t>::MIN as i128, <$t>::MAX as i128, stringify!($t))
                        .map(|x| x as $t)
                }
            }
        )*
    };
}
integers!(u32, u64, usize, i64);

impl FromJson for f64 {
    fn from_json(v: Value) -> Read<f64> {
        match &v {
            Value::Number(n) => Ok(n.as_f64().unwrap_or(f64::NAN)),
            _ => Err(invalid_type(&v, "f64")),
        }
    }
}

impl<T: FromJson> FromJson for Option<T> {
    fn from_json(v: Value) -> Read<Option<T>> {
        match v {
            Value::Null => Ok(None),
            v => T::from_json(v).map(Some),
        }
    }
}

/// The elements of a list, each read by `each` (a fault placed at its element).
#[inline(never)]
fn list(v: Value, each: &mut dyn FnMut(Value) -> Read<()>) -> Read<()> {
    let Value::Array(a) = v else {
        return Err(invalid_type(&v, "a sequence"));
    };
    for (i, x) in a.into_iter().enumerate() {
        each(x).map_err(|f| f.in_element(i))?;
    }
    Ok(())
}

impl<T: FromJson> FromJson for Vec<T> {
    #[inline(never)]
    fn from_json(v: Value) -> Read<Vec<T>> {
        let mut out = Vec::new();
        list(v, &mut |x| {
            out.push(T::from_json(x)?);
            Ok(())
        })?;
        Ok(out)
    }
}

/// The `n` elements of a tuple or an array as serde reads them (`expected` names it
/// in serde's words): each in order by `each`, a fault of the whole, not of the
/// element; too few elements is the whole's `invalid length`, too many (counted once
/// all are read) the list's.
#[inline(never)]
fn fixed(v: Value, n: usize, expected: &str, each: &mut dyn FnMut(Value) -> Read<()>) -> Read<()> {
    let Value::Array(a) = v else {
        return Err(invalid_type(&v, expected));
    };
    let len = a.len();
    let mut it = a.into_iter();
    for i in 0..n {
        let x = it.next().ok_or_else(|| invalid_length(i, expected))?;
        each(x).map_err(Fault::here)?;
    }
    if len > n {
        return Err(too_long(len));
    }
    Ok(())
}

/// serde_json's refusal of a list longer than what read it.
#[cold]
#[inline(never)]
fn too_long(len: usize) -> Fault {
    Fault::new(format!(
        "invalid length {len}, expected fewer elements in array"
    ))
}

impl<A: FromJson, B: FromJson> FromJson for (A, B) {
    fn from_json(v: Value) -> Read<(A, B)> {
        let (mut a, mut b) = (None, None);
        fixed(v, 2, "a tuple of size 2", &mut |x| {
            if a.is_none() {
                a = Some(A::from_json(x)?);
            } else {
                b = Some(B::from_json(x)?);
            }
            Ok(())
        })?;
        match (a, b) {
            (Some(a), Some(b)) => Ok((a, b)),
            _ => Err(invalid_length(0, "a tuple of size 2")),
        }
    }
}

impl<T: FromJson, const N: usize> FromJson for [T; N] {
    fn from_json(v: Value) -> Read<[T; N]> {
        let mut out = Vec::with_capacity(N);
        fixed(v, N, &format!("an array of length {N}"), &mut |x| {
            out.push(T::from_json(x)?);
            Ok(())
        })?;
        out.try_into()
            .map_err(|_| invalid_length(0, &format!("an array of length {N}")))
    }
}

/// A choice (a unit-only enum deriving `Deserialize`) named `name`, as serde reads
/// it. Only the name goes through serde (its derived name matcher, with serde's
/// message for an unknown name), so the names are written once, in the derive.
#[inline(never)]
fn name_of<T: DeserializeOwned>(name: &str) -> Read<T> {
    let d = serde::de::value::StrDeserializer::<serde::de::value::Error>::new(name);
    T::deserialize(d).map_err(|e| Fault::new(e.to_string()))
}

/// [`FromJson`] for a choice, read by its name as serde reads it from a `Value`: a
/// string, or an object of one key whose value is null.
pub fn choice<T: DeserializeOwned>(v: Value) -> Read<T> {
    name_of(&choice_name(v, &|k| name_of::<T>(k).map(drop))?)
}

/// The name a choice is given by in `v` ([`choice`]), `known` saying whether a name is
/// one of the choice's (or why not).
#[inline(never)]
fn choice_name(v: Value, known: &dyn Fn(&str) -> Read<()>) -> Read<String> {
    match v {
        Value::String(s) => Ok(s),
        Value::Object(m) => {
            let mut it = m.iter();
            match (it.next(), it.next(), it.next()) {
                (Some((k, x)), None, _) => {
                    known(k)?;
                    if x.is_null() {
                        Ok(k.clone())
                    } else {
                        Err(invalid_type(x, "unit"))
                    }
                }
                (first, second, third) => {
                    let f = Fault::new("invalid value: map, expected map with a single key");
                    // Of two keys, the one without which the object would read (the
                    // other a name with a null value) is blamed: the place serde's
                    // messages were given for it.
                    let reads = |(k, x): (&String, &Value)| x.is_null() && known(k).is_ok();
                    Err(match (first, second, third) {
                        (Some(a), Some(b), None) if reads(b) => f.in_field(a.0),
                        (Some(a), Some(b), None) if reads(a) => f.in_field(b.0),
                        _ => f,
                    })
                }
            }
        }
        _ => Err(invalid_type(&v, "string or map")),
    }
}

/// Declares [`FromJson`] for choices (unit-only enums deriving `Deserialize`): read by
/// name ([`choice`]).
#[macro_export]
macro_rules! choices {
    ($($t:ty),* $(,)?) => {
        $(
            impl $crate::de::FromJson for $t {
                fn from_json(v: $crate::de::Value) -> $crate::de::Read<$t> {
                    $crate::de::choice(v)
                }
            }
        )*
    };
}
pub use crate::choices;

/// How a struct was given: as an object, or as a list of its fields in order (which
/// serde also accepts), of this length.
#[derive(Clone, Copy)]
pub enum Form {
    Object,
    List(usize),
}

/// Where one field of a struct is read into: an `Option` (`None` until given) or a
/// parameter's field ([`ParamSlot`]). One impl per field type, shared by every struct.
pub trait Slot {
    /// Reads `v` into the slot.
    fn read(&mut self, v: Value) -> Read<()>;
}

impl<T: FromJson> Slot for Option<T> {
    fn read(&mut self, v: Value) -> Read<()> {
        *self = Some(T::from_json(v)?);
        Ok(())
    }
}

/// A field of a `params!` type as a [`Slot`]: read as its `Param::Read`.
pub struct ParamSlot<'a, P>(pub &'a mut P);

impl<P: crate::schema::Param> Slot for ParamSlot<'_, P> {
    fn read(&mut self, v: Value) -> Read<()> {
        *self.0 = P::from_read(P::Read::from_json(v)?);
        Ok(())
    }
}

/// Reads a struct's fields (named `names`, in declaration order, read into `slots`)
/// from `v` as serde's derive does: in an object every key must be a field, and a
/// fault is placed in its field; in a list (`expected` names the struct) the elements
/// are the fields in order, a fault placed in its element (which [`read_struct`] then
/// moves where serde's messages were placed), and more elements than fields are
/// refused.
#[inline(never)]
pub fn fields(
    v: Value,
    expected: &str,
    names: &'static [&'static str],
    slots: &mut [&mut dyn Slot],
) -> Read<Form> {
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let Some(i) = names.iter().position(|n| *n == k) else {
                    return Err(unknown_field(&k, names));
                };
                slots[i].read(x).map_err(|f| f.in_field(&k))?;
            }
            Ok(Form::Object)
        }
        Value::Array(a) => {
            let len = a.len();
            for (i, (slot, x)) in slots.iter_mut().zip(a).enumerate() {
                slot.read(x).map_err(|f| f.in_element(i))?;
            }
            if len > names.len() {
                return Err(too_long(len));
            }
            Ok(Form::List(len))
        }
        _ => Err(invalid_type(&v, expected)),
    }
}

/// A struct read from `v` by `raw` (its fields by [`fields`]); a fault of a struct
/// given as a list is placed as the culprit search placed serde's messages
/// ([`list_fault`]).
pub fn read_struct<T>(v: Value, raw: fn(Value) -> Read<T>) -> Read<T> {
    if !v.is_array() {
        return raw(v);
    }
    let list = v.clone();
    match raw(v) {
        Ok(t) => Ok(t),
        Err(f) => Err(list_fault(list, f, &|x| raw(x).err())),
    }
}

/// Where the culprit search placed serde's refusal of a struct given as the list
/// `list` (`whole` is the fault met first, `fault` reads a list as the struct and says
/// why not): only where an empty list reads does it try parts of the list, halving to
/// the first part that fails, and then blames that part's first element, read alone,
/// as the struct's first field (the field an element fills depends on the elements
/// before it, so the message may be of another field than the one met first).
/// Otherwise the list itself is at fault.
#[cold]
#[inline(never)]
fn list_fault(list: Value, whole: Fault, fault: &dyn Fn(Value) -> Option<Fault>) -> Fault {
    let Value::Array(a) = list else {
        return whole;
    };
    let part = |r: std::ops::Range<usize>| fault(Value::Array(a[r].to_vec()));
    if fault(Value::Array(Vec::new())).is_some() || part(0..a.len()).is_none() {
        return whole.here();
    }
    let (mut lo, mut hi) = (0, a.len());
    while hi - lo > 1 {
        let mid = lo + (hi - lo) / 2;
        if part(lo..mid).is_some() {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    match part(lo..lo + 1) {
        // Read alone, the element is the list's first: its fault is placed `[0]…`.
        Some(mut f) => {
            let inner = f.0.place.strip_prefix("[0]").unwrap_or("").to_string();
            f.0.place = inner;
            f.in_element(lo)
        }
        None => whole.here(),
    }
}

/// serde's refusal of a struct that lacks required field `i` (`name`), given in
/// `form`; `expected` names the struct (`struct Raw`) and `n` counts its fields.
#[cold]
#[inline(never)]
pub fn missing(form: Form, i: usize, name: &str, expected: &str, n: usize) -> Fault {
    match form {
        Form::Object => Fault::new(format!("missing field `{name}`")),
        Form::List(_) => invalid_length(i, &format!("{expected} with {n} elements")),
    }
}

/// Declares [`FromJson`] for a struct deriving `Deserialize` with
/// `deny_unknown_fields`: its fields in declaration order, each `required` or `default`
/// (`#[serde(default)]`, read as its type's default when absent).
#[macro_export]
macro_rules! json_struct {
    ($name:ident { $( $field:ident : $how:ident ),* $(,)? }) => {
        impl $crate::de::FromJson for $name {
            fn from_json(v: $crate::de::Value) -> $crate::de::Read<$name> {
                // The fields read from `v` (`de::read_struct`'s `raw`).
                #[inline(never)]
                fn raw(v: $crate::de::Value) -> $crate::de::Read<$name> {
                const NAMES: &[&str] = &[$(stringify!($field)),*];
                const N: usize = NAMES.len();
                const EXPECTED: &str = concat!("struct ", stringify!($name));
                $( let mut $field = None; )*
                let form = $crate::de::fields(v, EXPECTED, NAMES, &mut [
                    $( &mut $field as &mut dyn $crate::de::Slot, )*
                ])?;
                let mut n = 0usize;
                Ok($name {
                    $(
                        $field: {
                            n += 1;
                            $crate::json_struct!(@take $how, $field, form, n - 1, EXPECTED, N)
                        },
                    )*
                })
                }
                $crate::de::read_struct(v, raw)
            }
        }
    };
    (@take required, $field:ident, $form:expr, $i:expr, $expected:expr, $n:expr) => {
        match $field {
            Some(x) => x,
            None => {
                return Err($crate::de::missing($form, $i, stringify!($field), $expected, $n))
            }
        }
    };
    (@take default, $field:ident, $form:expr, $i:expr, $expected:expr, $n:expr) => {
        $field.unwrap_or_default()
    };
}
pub use crate::json_struct;

#[cfg(test)]
pub(crate) mod tests;
