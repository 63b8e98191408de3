//! The paper's six experiments (§4.2, Figures 2–7): flavour pond or wall × destination
//! [0], [45], [47], with the option sets A, H, L, A∪H, A∪L.
//!
//! Reading of the labels (the paper does not define them; Figure 1 shows the cells):
//! states numbered row-major over the 13 columns of the 13×13 grid, walls included.
//! - [45] = 3·13 + 6 = (3,6): the hallway of the top wall, "a hallway, which is one of
//!   the hand-crafted options" — this fits exactly.
//! - [47] = 3·13 + 8 = (3,8): two cells east of that hallway in the top-right room,
//!   "close to a hallway … part of many common paths". The text also calls it "the
//!   state on the left of the hallway"; that literal reading, (3,5), is available as
//!   [`Reading::Literal`].
//! - [0] would be (0,0), an outer wall; the nearest state, the room corner (1,1), is
//!   "in a corner, away from most common paths", so [0] = (1,1).
//!
//! Scales: full = the paper's 200 repetitions × 3000 episodes; quick = 20 × 300.

use crate::grid::Coord;

/// Which cell [47] is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reading {
    /// Row-major index 47 = (3,8) (the default).
    Index,
    /// "The state on the left of the hallway" = (3,5).
    Literal,
}

/// How big the runs are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    /// 20 repetitions × 300 episodes.
    Quick,
    /// The paper's 200 repetitions × 3000 episodes.
    Full,
}

impl Scale {
    pub fn repetitions(self) -> u32 {
        match self {
            Scale::Quick => 20,
            Scale::Full => 200,
        }
    }

    pub fn episodes(self) -> u32 {
        match self {
            Scale::Quick => 300,
            Scale::Full => 3000,
        }
    }
}

/// The seed of every paper experiment (the year of the paper).
pub const PAPER_SEED: u64 = 2015;

/// The option sets of the paper's figures.
pub const PAPER_SETS: [&str; 5] = ["A", "H", "L", "A+H", "A+L"];

/// One of the six experiments.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PaperSetup {
    /// `pond-0`, `wall-45`, …
    pub id: String,
    /// The preset: `four-rooms-pond` or `four-rooms-wall`.
    pub preset: &'static str,
    /// The paper's label: `[0]`, `[45]`, `[47]`.
    pub label: &'static str,
    pub destination: Coord,
    /// The paper's figure number.
    pub figure: u32,
}

/// The six setups in the paper's figure order (2: pond [0], 3: wall [0], 4: pond [45],
/// 5: wall [45], 6: pond [47], 7: wall [47]).
pub fn paper_setups(reading: Reading) -> Vec<PaperSetup> {
    let d47 = match reading {
        Reading::Index => Coord::new(3, 8),
        Reading::Literal => Coord::new(3, 5),
    };
    let dests = [
        ("0", "[0]", Coord::new(1, 1)),
        ("45", "[45]", Coord::new(3, 6)),
        ("47", "[47]", d47),
    ];
    let mut out = Vec::new();
    let mut figure = 2;
    for (tag, label, destination) in dests {
        for (flavour, preset) in [("pond", "four-rooms-pond"), ("wall", "four-rooms-wall")] {
            out.push(PaperSetup {
                id: format!("{flavour}-{tag}"),
                preset,
                label,
                destination,
                figure,
            });
            figure += 1;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn six_setups_in_figure_order_with_the_hallway_at_45() {
        let s = paper_setups(Reading::Index);
        assert_eq!(s.len(), 6);
        assert_eq!(s[0].id, "pond-0");
        assert_eq!(s[3].id, "wall-45");
        assert_eq!(s[3].destination, Coord::new(3, 6));
        assert_eq!(s[5].figure, 7);
        assert_eq!(
            paper_setups(Reading::Literal)[4].destination,
            Coord::new(3, 5)
        );
        // 45 and 47 as row-major indices over 13 columns.
        assert_eq!(3 * 13 + 6, 45);
        assert_eq!(3 * 13 + 8, 47);
    }
}
