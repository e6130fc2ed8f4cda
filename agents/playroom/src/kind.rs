//! How the Playroom agent's options learn their policies (seed §4.2.2, Fig. 4.9).

/// The four option-learning kinds of seed Fig. 4.9.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum OptionKind {
    /// No abstraction: the 30 effector–object differences (light and music dropped),
    /// 10th-order independent Fourier basis (330 terms per action), α = 0.001.
    None,
    /// The correct pair abstraction given in advance: Δx, Δy of the option's effector and
    /// object, full 10th-order basis (121 terms per action), α = 0.0025.
    Given,
    /// Starts as [`OptionKind::None`]; every execution's trajectory goes to the option's
    /// selection session, and once the commitment rule fires the option learns in the chosen
    /// abstraction from the selection's fitted value function.
    Selection,
    /// All 15 options exist from the start with the step-optimal policy
    /// ([`skillbus_sim::playroom::toward`]): "given pre-learned optimal option policies".
    Optimal,
}

impl OptionKind {
    pub const ALL: [OptionKind; 4] = [
        OptionKind::Optimal,
        OptionKind::Given,
        OptionKind::None,
        OptionKind::Selection,
    ];

    /// `none`, `given`, `selection`, `optimal`.
    pub fn name(self) -> &'static str {
        match self {
            OptionKind::None => "none",
            OptionKind::Given => "given",
            OptionKind::Selection => "selection",
            OptionKind::Optimal => "optimal",
        }
    }

    /// The kind named `name` (also `select` for selection).
    pub fn parse(name: &str) -> Option<OptionKind> {
        match name {
            "none" => Some(OptionKind::None),
            "given" => Some(OptionKind::Given),
            "selection" | "select" => Some(OptionKind::Selection),
            "optimal" => Some(OptionKind::Optimal),
            _ => None,
        }
    }

    /// Whether options are created on the fly (seed §4.2.1) rather than given from the start.
    pub fn discovers(self) -> bool {
        self != OptionKind::Optimal
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip() {
        for k in OptionKind::ALL {
            assert_eq!(OptionKind::parse(k.name()), Some(k));
        }
        assert_eq!(OptionKind::parse("select"), Some(OptionKind::Selection));
        assert_eq!(OptionKind::parse("flat"), None);
        assert!(!OptionKind::Optimal.discovers() && OptionKind::None.discovers());
    }
}
