//! Which end a tether runs from. A winch at the scene's `to` end makes the tether run from
//! that end: its ports are taken and its elements numbered from the drum, so that the coiling
//! (eq. 7) always starts at element 1. This is the one place that maps between that running
//! order and the scene's: the initial shape, the element names, the end outputs and the shape.

use crate::winch::{Winch, WinchEnd};

/// The running order of a tether of `n` elements against the scene's order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Layout {
    flipped: bool,
    n: usize,
}

impl Layout {
    /// The layout of a tether of `n` elements with the winch `winch`, if any.
    pub fn new(winch: Option<&Winch>, n: usize) -> Self {
        Self::from_drum(winch.map(Winch::at), n)
    }

    /// The layout of a tether of `n` elements with a drum at `drum`, if any.
    pub fn from_drum(drum: Option<WinchEnd>, n: usize) -> Self {
        Self {
            flipped: drum == Some(WinchEnd::To),
            n,
        }
    }

    /// Whether the tether runs from the scene's `to` end.
    pub fn flipped(&self) -> bool {
        self.flipped
    }

    /// A pair at the two ends, (`from`, `to`), in the other order: running to scene and scene to
    /// running (the same swap).
    pub fn ends<T>(&self, a: T, b: T) -> (T, T) {
        if self.flipped {
            (b, a)
        } else {
            (a, b)
        }
    }

    /// The scene's index (from 0 at the `from` end) of the element with running index `i`, and
    /// the other way round.
    pub fn element(&self, i: usize) -> usize {
        if self.flipped {
            self.n - 1 - i
        } else {
            i
        }
    }

    /// A list along the tether (elements, or nodes with the two ends) in the other order.
    pub fn reorder<T>(&self, list: &mut [T]) {
        if self.flipped {
            list.reverse();
        }
    }
}
