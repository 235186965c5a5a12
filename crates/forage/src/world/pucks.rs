//! The pucks: each puck's position, colour and presence, the count of present pucks of each
//! colour, and a grid of the present pucks with one layer per task whose entries carry the
//! pucks' positions. A robot's puck queries (grip, approach) read only its own task's layer,
//! in cell order, from contiguous memory; the camera's observation reads every layer.
//!
//! Every change to a puck (a grip, a regeneration, a recolouring, a move) goes through `Pucks`,
//! which notes it; `refresh`, at the start of each step, brings the grid up to date with the
//! changed pucks only (`Grid::update_placed`), so a step's few grips cost two linear passes
//! where a fresh build scattered every puck into its cell.

use crate::model::scenario::{MAX_TASKS, TaskIdx};
use crate::world::geometry::Vec2;
use crate::world::grid::{Grid, Located};

/// A puck as observers see it: where it is, its colour, whether it is in the arena.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Puck {
    /// Where it lies (for an absent puck, where it lay).
    pub position: Vec2,
    /// Its colour: the task whose robots forage it.
    pub colour: TaskIdx,
    /// False once gripped, until it regenerates (for good when pucks do not regenerate).
    pub present: bool,
}

/// Every puck of a run.
#[derive(Clone, Debug)]
pub(crate) struct Pucks {
    position: Vec<Vec2>,
    colour: Vec<TaskIdx>,
    present: Vec<bool>,
    /// Present pucks of each colour, kept with every change so that the puck share costs O(1).
    present_by_colour: [usize; MAX_TASKS],
    /// The present pucks, layer = colour.
    grid: Grid<Located>,
    /// The pucks changed since the grid last caught up.
    changed: Vec<u32>,
    /// The colours a puck may have: the grid's layers.
    n_layers: usize,
}

impl Pucks {
    /// Pucks at `positions` with `colours`, all present, over an arena whose bounding square
    /// has half-width `half_width_m`, in cells of about `cell_m`, for `n_tasks` colours.
    pub fn new(positions: Vec<Vec2>, colours: Vec<TaskIdx>, half_width_m: f64, cell_m: f64, n_tasks: usize) -> Pucks {
        assert_eq!(positions.len(), colours.len(), "a colour for every puck");
        let n = positions.len();
        let mut pucks = Pucks {
            present: vec![true; n],
            present_by_colour: [0; MAX_TASKS],
            grid: Grid::layered(half_width_m, cell_m, n, n_tasks),
            changed: Vec::new(),
            n_layers: n_tasks,
            position: positions,
            colour: colours,
        };
        for &colour in &pucks.colour {
            pucks.present_by_colour[colour.index()] += 1;
        }
        let (position, colour) = (&pucks.position, &pucks.colour);
        pucks.grid.rebuild_placed(n, |idx| Some((colour[idx].index(), position[idx])));
        pucks
    }

    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// The number of colours: the grid's layers.
    pub fn n_layers(&self) -> usize {
        self.n_layers
    }

    /// Puck `puck_idx` as observers see it.
    pub fn get(&self, puck_idx: usize) -> Puck {
        Puck { position: self.position[puck_idx], colour: self.colour[puck_idx], present: self.present[puck_idx] }
    }

    /// Every puck, by index.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = Puck> + '_ {
        (0..self.len()).map(|idx| self.get(idx))
    }

    pub fn position(&self, puck_idx: usize) -> Vec2 {
        self.position[puck_idx]
    }

    pub fn colour(&self, puck_idx: usize) -> TaskIdx {
        self.colour[puck_idx]
    }

    pub fn is_present(&self, puck_idx: usize) -> bool {
        self.present[puck_idx]
    }

    /// The number of present pucks of each colour.
    pub fn present_by_colour(&self) -> [usize; MAX_TASKS] {
        self.present_by_colour
    }

    /// The share of each colour among the present pucks (all 0 when none is present).
    pub fn share(&self) -> [f64; MAX_TASKS] {
        // Invariant: the running counts match the pucks (checked by a full scan in debug builds).
        debug_assert_eq!(self.present_by_colour, self.counted(), "the running puck counts drifted");
        let total: usize = self.present_by_colour.iter().sum();
        if total == 0 {
            return [0.0; MAX_TASKS];
        }
        self.present_by_colour.map(|c| c as f64 / total as f64)
    }

    /// The present pucks of each colour, by a scan.
    fn counted(&self) -> [usize; MAX_TASKS] {
        let mut counts = [0usize; MAX_TASKS];
        for (colour, _) in self.colour.iter().zip(&self.present).filter(|(_, present)| **present) {
            counts[colour.index()] += 1;
        }
        counts
    }

    /// The grid of the present pucks, one layer per colour, as of the last `refresh`.
    pub fn grid(&self) -> &Grid<Located> {
        &self.grid
    }

    /// Takes puck `puck_idx` out of the arena, if it is still there (a robot earlier in the
    /// step may have gripped it): its colour, or `None`.
    pub fn take(&mut self, puck_idx: usize) -> Option<TaskIdx> {
        if !self.present[puck_idx] {
            return None;
        }
        self.present[puck_idx] = false;
        let colour = self.colour[puck_idx];
        self.present_by_colour[colour.index()] -= 1;
        self.changed.push(puck_idx as u32);
        Some(colour)
    }

    /// Puts puck `puck_idx` (absent) back into the arena at `position`, in its colour.
    pub fn put(&mut self, puck_idx: usize, position: Vec2) {
        debug_assert!(!self.present[puck_idx], "a puck put back while present");
        self.position[puck_idx] = position;
        self.present[puck_idx] = true;
        self.present_by_colour[self.colour[puck_idx].index()] += 1;
        self.changed.push(puck_idx as u32);
    }

    /// Moves puck `puck_idx` (present) to `position`.
    pub fn move_to(&mut self, puck_idx: usize, position: Vec2) {
        self.position[puck_idx] = position;
        self.changed.push(puck_idx as u32);
    }

    /// Gives puck `puck_idx` (present) the colour `colour`.
    pub fn recolour(&mut self, puck_idx: usize, colour: TaskIdx) {
        debug_assert!(self.present[puck_idx], "an absent puck recoloured");
        self.present_by_colour[self.colour[puck_idx].index()] -= 1;
        self.present_by_colour[colour.index()] += 1;
        self.colour[puck_idx] = colour;
        self.changed.push(puck_idx as u32);
    }

    /// Brings the grid up to date with every change since the last refresh.
    pub fn refresh(&mut self) {
        if self.changed.is_empty() {
            return;
        }
        let (position, colour, present) = (&self.position, &self.colour, &self.present);
        self.grid.update_placed(&mut self.changed, |idx| present[idx].then(|| (colour[idx].index(), position[idx])));
    }

    /// Bytes of heap the pucks hold.
    pub fn heap_bytes(&self) -> usize {
        self.position.capacity() * std::mem::size_of::<Vec2>()
            + self.colour.capacity() * std::mem::size_of::<TaskIdx>()
            + self.present.capacity()
            + self.grid.heap_bytes()
            + self.changed.capacity() * std::mem::size_of::<u32>()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scene() -> Pucks {
        let positions = vec![Vec2::new(0.0, 0.0), Vec2::new(1.0, 1.0), Vec2::new(-2.0, 3.0), Vec2::new(4.0, -4.0)];
        let colours = vec![TaskIdx(0), TaskIdx(1), TaskIdx(0), TaskIdx(2)];
        Pucks::new(positions, colours, 10.0, 2.5, 3)
    }

    /// The pucks of a layer, by a query over the whole arena.
    fn in_layer(pucks: &Pucks, layer: usize) -> Vec<(u32, Vec2)> {
        let mut found = Vec::new();
        pucks.grid().for_each_in_layer_box(layer, Vec2::new(-10.0, -10.0), Vec2::new(10.0, 10.0), |e| {
            found.push((e.idx, e.position));
        });
        found.sort_unstable_by_key(|&(idx, _)| idx);
        found
    }

    /// Each change shows in the counts at once and in the grid after a refresh.
    #[test]
    fn changes_reach_the_counts_and_the_grid() {
        let mut pucks = scene();
        assert_eq!(pucks.present_by_colour()[..3], [2, 1, 1]);
        assert_eq!(in_layer(&pucks, 0), vec![(0, Vec2::new(0.0, 0.0)), (2, Vec2::new(-2.0, 3.0))]);
        assert_eq!(pucks.take(0), Some(TaskIdx(0)));
        assert_eq!(pucks.take(0), None, "a puck taken twice in a step goes to the first");
        pucks.recolour(3, TaskIdx(1));
        pucks.move_to(2, Vec2::new(5.0, 5.0));
        pucks.refresh();
        assert_eq!(pucks.present_by_colour()[..3], [1, 2, 0]);
        assert_eq!(in_layer(&pucks, 0), vec![(2, Vec2::new(5.0, 5.0))]);
        assert_eq!(in_layer(&pucks, 1), vec![(1, Vec2::new(1.0, 1.0)), (3, Vec2::new(4.0, -4.0))]);
        assert!(in_layer(&pucks, 2).is_empty());
        pucks.put(0, Vec2::new(-1.0, -1.0));
        pucks.refresh();
        assert_eq!(in_layer(&pucks, 0), vec![(0, Vec2::new(-1.0, -1.0)), (2, Vec2::new(5.0, 5.0))]);
        assert_eq!(pucks.share()[..3], [0.5, 0.5, 0.0]);
        assert_eq!(pucks.get(0), Puck { position: Vec2::new(-1.0, -1.0), colour: TaskIdx(0), present: true });
    }
}
