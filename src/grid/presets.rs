//! Built-in worlds: Sutton, Precup & Singh's (1999) four rooms in the paper's two
//! flavours, an open room, and a seeded random maze.

use super::{Cell, Coord, Grid};
use crate::error::{Error, Result};
use crate::rng::{stream, Rng};

/// The four-rooms layout of Sutton, Precup & Singh (1999), 13×13 with its outer walls:
/// 104 free cells, hallways at (3,6), (6,2), (7,9) and (10,6). `G` is the corner (1,1),
/// the paper's destination [0] (see `experiment::paper` for the reading of its labels).
const FOUR_ROOMS: [&str; 13] = [
    "#############",
    "#G....#.....#",
    "#.....#.....#",
    "#...........#",
    "#.....#.....#",
    "#.....#.....#",
    "##.####.....#",
    "#.....###.###",
    "#.....#.....#",
    "#.....#.....#",
    "#...........#",
    "#.....#.....#",
    "#############",
];

/// The four hallways of the four-rooms layout, (row, col): the hand-made subgoals H.
pub const FOUR_ROOMS_HALLWAYS: [Coord; 4] = [
    Coord { row: 3, col: 6 },
    Coord { row: 6, col: 2 },
    Coord { row: 7, col: 9 },
    Coord { row: 10, col: 6 },
];

/// Names accepted by [`Preset::from_name`].
pub const PRESET_NAMES: [&str; 4] = ["four-rooms-wall", "four-rooms-pond", "open-room", "maze"];

/// A built-in world.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Preset {
    /// Four rooms separated by walls (the setting of Sutton et al.).
    FourRoomsWall,
    /// Four rooms separated by ponds: the 17 inner barrier cells become ponds, the outer
    /// ring stays wall (121 states). The paper's "pond" flavour.
    FourRoomsPond,
    /// One room: outer walls, everything inside free.
    OpenRoom,
    /// A perfect maze carved by a seeded depth-first search.
    Maze,
}

impl Preset {
    pub fn from_name(name: &str) -> Result<Preset> {
        match name {
            "four-rooms-wall" => Ok(Preset::FourRoomsWall),
            "four-rooms-pond" => Ok(Preset::FourRoomsPond),
            "open-room" => Ok(Preset::OpenRoom),
            "maze" => Ok(Preset::Maze),
            _ => Err(Error::UnknownPreset {
                name: name.to_string(),
                known: PRESET_NAMES.join(", "),
            }),
        }
    }

    /// The preset's grid. `size` (width, height) applies to the open room (default 13×13)
    /// and the maze (default 21×21); `seed` to the maze only.
    pub fn grid(self, size: Option<(usize, usize)>, seed: u64) -> Result<Grid> {
        match self {
            Preset::FourRoomsWall | Preset::FourRoomsPond => {
                if size.is_some_and(|s| s != (13, 13)) {
                    return Err(Error::InvalidRequest(
                        "the four-rooms presets are 13×13; width and height apply to open-room and maze".into(),
                    ));
                }
                let mut g = Grid::from_rows(&FOUR_ROOMS)?;
                if self == Preset::FourRoomsPond {
                    for i in 0..g.cells.len() {
                        let c = g.coord(i);
                        let outer = c.row == 0 || c.col == 0 || c.row == 12 || c.col == 12;
                        if g.cells[i] == Cell::Wall && !outer {
                            g.cells[i] = Cell::Pond;
                        }
                    }
                }
                Ok(g)
            }
            Preset::OpenRoom => {
                let (w, h) = size.unwrap_or((13, 13));
                open_room(w, h)
            }
            Preset::Maze => {
                let (w, h) = size.unwrap_or((21, 21));
                maze(w, h, seed)
            }
        }
    }

    /// The hand-made subgoals that come with the preset: the hallways for four rooms.
    pub fn hand_subgoals(self) -> Vec<Coord> {
        match self {
            Preset::FourRoomsWall | Preset::FourRoomsPond => FOUR_ROOMS_HALLWAYS.to_vec(),
            _ => Vec::new(),
        }
    }
}

/// An open room: walls on the border, free inside, destination at the top-left inner
/// cell. Sides of 2 have no inside, so the room is then all free.
pub fn open_room(width: usize, height: usize) -> Result<Grid> {
    let mut g = Grid::new(width, height)?;
    if width < 3 || height < 3 {
        g.set_destination(Coord::new(0, 0))?;
        return Ok(g);
    }
    g.set_destination(Coord::new(1, 1))?;
    for i in 0..g.cells.len() {
        let c = g.coord(i);
        if c.row == 0 || c.col == 0 || c.row == height - 1 || c.col == width - 1 {
            g.cells[i] = Cell::Wall;
        }
    }
    Ok(g)
}

/// A perfect maze (one path between any two cells) carved by randomised depth-first
/// search on the odd coordinates, from the seed's `MAZE` stream. The destination is the
/// carved cell farthest right on the bottom carved row. Sides below 3 give an open grid.
pub fn maze(width: usize, height: usize, seed: u64) -> Result<Grid> {
    let mut g = Grid::new(width, height)?;
    if width < 3 || height < 3 {
        g.set_destination(Coord::new(0, 0))?;
        return Ok(g);
    }
    g.cells.fill(Cell::Wall);
    let (cw, ch) = ((width - 1) / 2, (height - 1) / 2);
    let at = |r: usize, c: usize| (2 * r + 1) * width + 2 * c + 1;
    let mut rng = Rng::stream(seed, &[stream::MAZE]);
    let mut visited = vec![false; cw * ch];
    let mut stack = vec![(0usize, 0usize)];
    visited[0] = true;
    g.cells[at(0, 0)] = Cell::Free;
    while let Some(&(r, c)) = stack.last() {
        let mut options = [(0usize, 0usize); 4];
        let mut n = 0;
        if r > 0 && !visited[(r - 1) * cw + c] {
            options[n] = (r - 1, c);
            n += 1;
        }
        if r + 1 < ch && !visited[(r + 1) * cw + c] {
            options[n] = (r + 1, c);
            n += 1;
        }
        if c > 0 && !visited[r * cw + c - 1] {
            options[n] = (r, c - 1);
            n += 1;
        }
        if c + 1 < cw && !visited[r * cw + c + 1] {
            options[n] = (r, c + 1);
            n += 1;
        }
        if n == 0 {
            stack.pop();
            continue;
        }
        let (nr, nc) = options[rng.below(n as u32) as usize];
        visited[nr * cw + nc] = true;
        g.cells[at(nr, nc)] = Cell::Free;
        // The wall between the two cells.
        g.cells[(r + nr + 1) * width + (c + nc + 1)] = Cell::Free;
        stack.push((nr, nc));
    }
    g.destination = at(ch - 1, cw - 1);
    Ok(g)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn four_rooms_wall_has_104_free_cells_and_four_hallways() {
        let g = Preset::FourRoomsWall.grid(None, 0).unwrap();
        assert_eq!(g.n_open(), 104);
        for h in FOUR_ROOMS_HALLWAYS {
            assert_eq!(g.cell(h).unwrap(), Cell::Free);
            // A hallway sits between two walls, on a line of the barrier.
            let (r, c) = (h.row, h.col);
            let vertical = g.cell(Coord::new(r - 1, c)).unwrap() == Cell::Wall
                && g.cell(Coord::new(r + 1, c)).unwrap() == Cell::Wall;
            let horizontal = g.cell(Coord::new(r, c - 1)).unwrap() == Cell::Wall
                && g.cell(Coord::new(r, c + 1)).unwrap() == Cell::Wall;
            assert!(vertical || horizontal, "hallway {h} is not between walls");
        }
    }

    #[test]
    fn four_rooms_pond_has_17_ponds_and_121_states() {
        let g = Preset::FourRoomsPond.grid(None, 0).unwrap();
        assert_eq!(g.n_open(), 121);
        assert_eq!(g.cells().iter().filter(|&&c| c == Cell::Pond).count(), 17);
    }

    #[test]
    fn maze_is_connected_and_seeded() {
        let a = maze(21, 15, 4).unwrap();
        let b = maze(21, 15, 4).unwrap();
        let c = maze(21, 15, 5).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
        // A perfect maze on 10×7 cells has 70 cells and 69 carved walls.
        assert_eq!(a.n_open(), 70 + 69);
    }

    #[test]
    fn unknown_presets_list_the_known_ones() {
        let e = Preset::from_name("five-rooms").unwrap_err().to_string();
        assert!(e.contains("four-rooms-wall") && e.contains("maze"), "{e}");
    }
}
