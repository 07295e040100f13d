//! A player's evaluation state, apart from the [`Animator`] it plays: what ozz-animation
//! calls a sampling context.

use super::{Animator, Pose};
use crate::timing::TimeCursor;

/// One playhead's evaluation state for an [`Animator`]: each track's key cursor (so steady
/// forward playback finds each track's interval in O(1)) and the scratch world poses of the
/// tracks that depend on others. The caller owns it, so one animator serves any number of
/// playheads, on any threads. A playhead fits any animator: evaluation resizes it to the
/// animator's track count (allocating only then) and its cursors are only search hints, so the
/// poses do not depend on what it evaluated before.
#[derive(Clone, Debug, Default)]
pub struct Playhead {
    cursors: Vec<TimeCursor>,
    world: Vec<Pose>,
}

impl Playhead {
    /// A playhead sized for `animator`.
    pub fn new(animator: &Animator) -> Self {
        let mut p = Self::default();
        p.fit(animator.len());
        p
    }

    /// The cursors and world scratch, sized for `tracks` tracks.
    #[inline]
    pub(super) fn fit(&mut self, tracks: usize) -> (&mut [TimeCursor], &mut [Pose]) {
        if self.cursors.len() != tracks {
            self.cursors.resize(tracks, TimeCursor::default());
            self.world.resize(tracks, Pose::default());
        }
        (&mut self.cursors, &mut self.world)
    }
}
