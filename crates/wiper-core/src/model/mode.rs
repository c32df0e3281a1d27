//! The discrete state of the hybrid system: the tip's state (slip in a direction, stick, or free
//! flight off the glass) and the shoulder-contact state (Eq. 1's three branches).

use std::fmt;

/// The state of the tip: on the glass in slip or stick (Section 2.3), or off it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Tip {
    /// Slip with sign(v̇3) = `dir` (±1), dynamic friction Eq. 8-11.
    Slip {
        /// +1 or −1.
        dir: i8,
    },
    /// Stick, the tip held at v3 = `alpha` (m) by the Baumgarte-stabilised constraint
    /// (Eqs. 46-51): α is where the tip came to rest.
    Stick {
        /// Where the tip is held (m).
        alpha: f64,
    },
    /// Off the glass after a lift-off (N = 0), until it lands (beyond the paper: MODEL.md,
    /// "After the lift-off").
    Flight,
}

/// Which branch of the restoring moment Eq. 1 is active.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Contact {
    /// θ+θ0 < -θ_c: shoulder touches the head on the negative side (stiffness k12).
    Minus,
    /// |θ+θ0| ≤ θ_c: no shoulder contact (stiffness k11).
    Free,
    /// θ+θ0 > θ_c: shoulder touches the head on the positive side (stiffness k12).
    Plus,
}

impl Contact {
    /// The branch that contains the angle θ+θ0 = `rel` (radians).
    pub fn of(rel: f64, theta_c: f64) -> Contact {
        if rel > theta_c {
            Contact::Plus
        } else if rel < -theta_c {
            Contact::Minus
        } else {
            Contact::Free
        }
    }
    /// Its name in specs, files and messages.
    pub fn as_str(self) -> &'static str {
        match self {
            Contact::Minus => "contact-",
            Contact::Free => "free",
            Contact::Plus => "contact+",
        }
    }
}

impl Tip {
    /// Its name in specs, files and messages.
    pub fn as_str(self) -> &'static str {
        match self {
            Tip::Slip { dir } if dir > 0 => "slip+",
            Tip::Slip { .. } => "slip-",
            Tip::Stick { .. } => "stick",
            Tip::Flight => "flight",
        }
    }
    /// The state without its direction: `stick`, `slip` or `flight`.
    pub fn state(self) -> &'static str {
        match self {
            Tip::Slip { .. } => "slip",
            Tip::Stick { .. } => "stick",
            Tip::Flight => "flight",
        }
    }
    /// Whether this is the stick state.
    pub fn is_stick(self) -> bool {
        matches!(self, Tip::Stick { .. })
    }
    /// Whether the tip is off the glass.
    pub fn is_flight(self) -> bool {
        matches!(self, Tip::Flight)
    }
}

/// The full discrete state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mode {
    /// The tip: stick, slip or flight.
    pub tip: Tip,
    /// The shoulder: free, or touching the head on one side.
    pub contact: Contact,
}

impl fmt::Display for Mode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.tip.as_str(), self.contact.as_str())
    }
}
