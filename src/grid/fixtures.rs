//! The shared test maps of `tests/data/` (see its README), for the unit tests of every
//! module: compiled in, so they build for wasm too.

/// Four rooms, 13×13 with its outer walls, the destination in the corner (1,1).
pub(crate) const FOUR_ROOMS: &str = include_str!("../../tests/data/four-rooms.txt");
/// One row `G . . . .` under a wall: states 0..5, 0 the destination.
pub(crate) const CORRIDOR: &str = include_str!("../../tests/data/corridor.txt");
/// The destination walled off from the only other state.
pub(crate) const WALLED_IN: &str = include_str!("../../tests/data/walled-in.txt");
