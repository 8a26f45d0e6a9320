//! The aligned text tables the benchmark commands print: a header line, then one line per row
//! whose cells are padded to their columns' widths and separated by two spaces.

/// How a column pads its cells.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Align {
    /// Text: the cell first, spaces after.
    Left,
    /// Numbers: spaces first, the cell after.
    Right,
}

/// One column: its width (the cells are never cut) and how it pads them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Column {
    /// The width, in characters.
    pub width: usize,
    /// The padding.
    pub align: Align,
}

/// A text column `width` characters wide.
pub(crate) const fn left(width: usize) -> Column {
    Column {
        width,
        align: Align::Left,
    }
}

/// A number column `width` characters wide.
pub(crate) const fn right(width: usize) -> Column {
    Column {
        width,
        align: Align::Right,
    }
}

/// A table being written: the header line, then [`TextTable::row`] per row.
pub(crate) struct TextTable<'a> {
    /// The columns, in order.
    columns: &'a [Column],
    /// The text so far.
    text: String,
}

impl<'a> TextTable<'a> {
    /// A table of `columns` under the `header` line.
    pub(crate) fn new(header: &str, columns: &'a [Column]) -> Self {
        let mut text = String::from(header);
        text.push('\n');
        TextTable { columns, text }
    }

    /// One row: each cell padded to its column, two spaces between columns.
    pub(crate) fn row<const N: usize>(&mut self, cells: [String; N]) {
        debug_assert_eq!(N, self.columns.len(), "one cell per column");
        for (k, (cell, column)) in cells.iter().zip(self.columns).enumerate() {
            if k > 0 {
                self.text.push_str("  ");
            }
            let width = column.width;
            self.text.push_str(&match column.align {
                Align::Left => format!("{cell:<width$}"),
                Align::Right => format!("{cell:>width$}"),
            });
        }
        self.text.push('\n');
    }

    /// A line of its own under the rows (a note, a total).
    pub(crate) fn line(&mut self, text: &str) {
        self.text.push_str(text);
        self.text.push('\n');
    }

    /// The table's text.
    pub(crate) fn finish(self) -> String {
        self.text
    }
}

/// `x` with `decimals` digits after the point, as `{:.N}`.
pub(crate) fn fixed(x: f64, decimals: usize) -> String {
    format!("{x:.decimals$}")
}

/// `x` in scientific notation with `decimals` digits after the point, as `{:.Ne}`.
pub(crate) fn sci(x: f64, decimals: usize) -> String {
    format!("{x:.decimals$e}")
}
