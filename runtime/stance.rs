//! Which foot is on the ground: the one `Stance` of mtc (model, gait tables, MPC, foot
//! placement, and the offline gait format all use this type).

/// Which foot is on the ground. The discriminant indexes the per-leg arrays of the core
/// (`[left, right]`, the protocol's leg order).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Stance {
    /// Left foot on the ground (index 0 of the per-leg arrays; the default).
    #[default]
    Left = 0,
    /// Right foot on the ground (index 1).
    Right = 1,
}

impl Stance {
    /// Both stances, in index order.
    pub const BOTH: [Stance; 2] = [Stance::Left, Stance::Right];

    /// The other leg.
    pub fn other(self) -> Stance {
        match self {
            Stance::Left => Stance::Right,
            Stance::Right => Stance::Left,
        }
    }

    /// Index into `[left, right]` arrays.
    pub fn index(self) -> usize {
        self as usize
    }

    /// Lower-case name (`left`, `right`), as in the gait format and on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Stance::Left => "left",
            Stance::Right => "right",
        }
    }

    /// Parses [`Stance::name`].
    pub fn from_name(s: &str) -> Option<Stance> {
        match s {
            "left" => Some(Stance::Left),
            "right" => Some(Stance::Right),
            _ => None,
        }
    }
}
