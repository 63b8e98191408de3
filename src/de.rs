//! Deserialisation helpers shared by the request structs (the JSON text itself is read
//! by [`crate::json`]).

use serde::{Deserialize, Deserializer};

/// A count or size read from a request as a `u32` and held as `usize`. Reading it as
/// `usize` would accept 2^32 and more natively but not in wasm (32-bit `usize`), so the
/// same request would be refused with different messages; every limit a request meets
/// is far below 2^32.
pub(crate) fn u32_usize<'de, D: Deserializer<'de>>(d: D) -> Result<usize, D::Error> {
    u32::deserialize(d).map(|v| v as usize)
}
