//! The rows active at each vertex, all in one array: vertex v's are
//! `rows[starts[v]..starts[v + 1]]`.
//!
//! Both vertex enumerations produce one such list per vertex, and the facets are read off it
//! (a row is a facet when its vertices span a hyperplane). One vector per vertex was a third
//! of the polar path's allocations, and in the walk one vector per vertex, held until the end
//! and then freed, cost as much as a tenth of a rounded 6-D conversion.

/// The active rows of vertex after vertex.
#[derive(Debug, Clone, PartialEq, Eq)]
pub(super) struct Incidence {
    rows: Vec<usize>,
    starts: Vec<usize>,
}

impl Default for Incidence {
    fn default() -> Self {
        Self::with_capacity(0, 0)
    }
}

impl Incidence {
    pub(super) fn with_capacity(vertices: usize, rows: usize) -> Self {
        let mut starts = Vec::with_capacity(vertices + 1);
        starts.push(0);
        Self {
            rows: Vec::with_capacity(rows),
            starts,
        }
    }

    /// Appends the next vertex's rows.
    pub(super) fn push(&mut self, active: &[usize]) {
        self.rows.extend_from_slice(active);
        self.starts.push(self.rows.len());
    }

    pub(super) fn len(&self) -> usize {
        self.starts.len() - 1
    }

    /// No vertex, keeping the arrays' capacity.
    pub(super) fn clear(&mut self) {
        self.rows.clear();
        self.starts.truncate(1);
    }

    pub(super) fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Vertex v's rows.
    pub(super) fn of(&self, v: usize) -> &[usize] {
        &self.rows[self.starts[v]..self.starts[v + 1]]
    }

    /// Every vertex's rows, one after the other.
    pub(super) fn all_rows(&self) -> &[usize] {
        &self.rows
    }

    /// The vertices `keep`, in that order.
    pub(super) fn kept(&self, keep: &[usize]) -> Self {
        let mut out = Self::with_capacity(keep.len(), self.rows.len());
        keep.iter().for_each(|&v| out.push(self.of(v)));
        out
    }
}
