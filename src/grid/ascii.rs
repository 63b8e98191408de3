//! The ASCII map format: one line per row, `#` wall, `~` pond, `.` free, `G` destination.
//! Used for import/export on the page, in requests (`"map"`), and for test fixtures.

use super::{check_size, Cell, Coord, Grid};
use crate::error::{Error, Result};

impl Grid {
    /// Parses a map given as rows. Trailing `\r` is ignored; so are empty lines at the end.
    pub fn from_rows<S: AsRef<str>>(rows: &[S]) -> Result<Grid> {
        let mut rows: Vec<&str> = rows
            .iter()
            .map(|r| r.as_ref().trim_end_matches('\r'))
            .collect();
        while rows.last().is_some_and(|r| r.is_empty()) {
            rows.pop();
        }
        if rows.is_empty() {
            return Err(Error::EmptyMap);
        }
        let width = rows[0].chars().count();
        let height = rows.len();
        // Check the size before looking at each row, so a huge map fails fast.
        if height > super::MAX_SIDE || width > super::MAX_SIDE {
            return Err(Error::GridSize {
                width,
                height,
                min: super::MIN_SIDE,
                max: super::MAX_SIDE,
            });
        }
        let mut cells = Vec::with_capacity(width * height);
        let mut destination: Option<Coord> = None;
        for (row, line) in rows.iter().enumerate() {
            let len = line.chars().count();
            if len != width {
                return Err(Error::RaggedMap {
                    row,
                    len,
                    expected: width,
                });
            }
            for (col, ch) in line.chars().enumerate() {
                let cell = match ch {
                    '#' => Cell::Wall,
                    '~' => Cell::Pond,
                    '.' => Cell::Free,
                    'G' => {
                        if let Some(first) = destination {
                            return Err(Error::TwoDestinations {
                                first_row: first.row,
                                first_col: first.col,
                                row,
                                col,
                            });
                        }
                        destination = Some(Coord::new(row, col));
                        Cell::Free
                    }
                    _ => return Err(Error::UnknownMapChar { row, col, ch }),
                };
                cells.push(cell);
            }
        }
        check_size(width, height)?;
        let d = destination.ok_or(Error::NoDestination)?;
        Ok(Grid {
            width,
            height,
            cells,
            destination: d.row * width + d.col,
        })
    }

    /// Parses a map given as one string with a line per row.
    pub fn from_ascii(text: &str) -> Result<Grid> {
        let rows: Vec<&str> = text.split('\n').collect();
        Grid::from_rows(&rows)
    }

    /// The map as rows of characters.
    pub fn to_rows(&self) -> Vec<String> {
        (0..self.height)
            .map(|row| {
                (0..self.width)
                    .map(|col| {
                        let i = row * self.width + col;
                        if i == self.destination {
                            'G'
                        } else {
                            match self.cells[i] {
                                Cell::Free => '.',
                                Cell::Wall => '#',
                                Cell::Pond => '~',
                            }
                        }
                    })
                    .collect()
            })
            .collect()
    }

    /// The map as one string, a line per row, ending with a newline.
    pub fn to_ascii(&self) -> String {
        let mut s = self.to_rows().join("\n");
        s.push('\n');
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_map_round_trips() {
        let text = "#####\n#..G#\n#.~.#\n#####\n";
        let g = Grid::from_ascii(text).unwrap();
        assert_eq!((g.width(), g.height()), (5, 4));
        assert_eq!(g.destination(), Coord::new(1, 3));
        assert_eq!(g.cell(Coord::new(2, 2)).unwrap(), Cell::Pond);
        assert_eq!(g.to_ascii(), text);
    }

    #[test]
    fn windows_line_endings_are_accepted() {
        let g = Grid::from_ascii("..\r\n.G\r\n").unwrap();
        assert_eq!(g.destination(), Coord::new(1, 1));
    }

    #[test]
    fn malformed_maps_are_refused_with_the_reason() {
        assert_eq!(Grid::from_ascii(""), Err(Error::EmptyMap));
        assert!(matches!(
            Grid::from_ascii("...\n.G\n"),
            Err(Error::RaggedMap {
                row: 1,
                len: 2,
                expected: 3
            })
        ));
        assert!(matches!(
            Grid::from_ascii("..\n.x\n"),
            Err(Error::UnknownMapChar {
                row: 1,
                col: 1,
                ch: 'x'
            })
        ));
        assert_eq!(Grid::from_ascii("..\n..\n"), Err(Error::NoDestination));
        assert!(matches!(
            Grid::from_ascii("G.\n.G\n"),
            Err(Error::TwoDestinations { .. })
        ));
        assert!(matches!(
            Grid::from_ascii("G\n"),
            Err(Error::GridSize { .. })
        ));
        let wide = format!("G{}\n", ".".repeat(200));
        assert!(matches!(
            Grid::from_ascii(&wide),
            Err(Error::GridSize { .. })
        ));
    }
}
