//! The words every layer shares: which mission, which landing, which flight phase. A leaf:
//! the catalog (an aircraft's landing), the missions and the outputs all name these, and this
//! module imports nothing of the crate.

use serde::{Deserialize, Serialize};

/// Main mission or reserve (Table 1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Mission {
    Main,
    Reserve,
}

/// How the transition descent ends (Sec. 3.2.2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Landing {
    /// Mirror of the climb, level attitude (Table 5's Eq. 27 coefficients).
    Vertical,
    /// Linear glide at the pitch of Eq. 35.
    NonVertical,
}

/// The flight phases, as the paper consolidates them (Sec. 2.1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SegmentKind {
    HoverClimb,
    TransitionClimb,
    Cruise,
    TransitionDescent,
    HoverDescent,
}

impl Mission {
    pub fn name(self) -> &'static str {
        match self {
            Mission::Main => "main",
            Mission::Reserve => "reserve",
        }
    }
}

impl Landing {
    pub fn name(self) -> &'static str {
        match self {
            Landing::Vertical => "vertical",
            Landing::NonVertical => "non_vertical",
        }
    }
}

impl SegmentKind {
    pub const ALL: [SegmentKind; 5] = [
        SegmentKind::HoverClimb,
        SegmentKind::TransitionClimb,
        SegmentKind::Cruise,
        SegmentKind::TransitionDescent,
        SegmentKind::HoverDescent,
    ];

    pub fn name(self) -> &'static str {
        match self {
            SegmentKind::HoverClimb => "hover_climb",
            SegmentKind::TransitionClimb => "transition_climb",
            SegmentKind::Cruise => "cruise",
            SegmentKind::TransitionDescent => "transition_descent",
            SegmentKind::HoverDescent => "hover_descent",
        }
    }
}

/// A number as a message shows it: plain in the usual range, in exponent form far outside it
/// (`1e300`, not the 301 digits of `{}`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl std::fmt::Display for Num {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let a = self.0.abs();
        if a.is_finite() && (a >= 1e9 || (a > 0.0 && a < 1e-4)) {
            write!(f, "{:e}", self.0)
        } else {
            write!(f, "{}", self.0)
        }
    }
}
