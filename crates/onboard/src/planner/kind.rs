//! The planners the command line knows, and each one's name: the one place a
//! planner's name is written (its law's [`super::Law::KIND`] points here).

/// The planners the command line knows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PlannerKind {
    /// The paper's escape-force method (the default).
    Escape,
    /// Eq. 1 alone: follows the GME, avoids nothing (the reference).
    Follow,
    /// D-APF as the paper describes its ref. \[20\].
    Dapf,
    /// Khatib's general artificial potential field.
    Apf,
    /// An ArduPilot BendyRuler-style bearing prober.
    BendyRuler,
    /// A PX4 Collision-Prevention-style velocity limiter.
    Cp,
}

impl PlannerKind {
    /// Every planner, in the order `escapefield planners` lists them.
    pub const ALL: &'static [PlannerKind] = &[
        PlannerKind::Escape,
        PlannerKind::Follow,
        PlannerKind::Dapf,
        PlannerKind::Apf,
        PlannerKind::BendyRuler,
        PlannerKind::Cp,
    ];

    /// The name the command line and the scenario's `[planner.NAME]` table use.
    pub fn name(&self) -> &'static str {
        match self {
            PlannerKind::Escape => "escape",
            PlannerKind::Follow => "follow",
            PlannerKind::Dapf => "dapf",
            PlannerKind::Apf => "apf",
            PlannerKind::BendyRuler => "bendyruler",
            PlannerKind::Cp => "cp",
        }
    }

    /// One line on what it is.
    pub fn description(&self) -> &'static str {
        match self {
            PlannerKind::Escape => {
                "the paper's escape-force method: Eq. 1-3 with gating, side choice and a braking cap (default)"
            }
            PlannerKind::Follow => "Eq. 1 alone: follows the GME, avoids nothing (reference)",
            PlannerKind::Dapf => {
                "D-APF (the paper's ref. [20]): exponential attraction and repulsion, climbs over obstacles ahead"
            }
            PlannerKind::Apf => "general APF (Khatib 1986): linear attraction, 1/rho repulsion within rho0",
            PlannerKind::BendyRuler => {
                "ArduPilot BendyRuler-style: probes bearings left and right over a lookahead, keeps the first clear one"
            }
            PlannerKind::Cp => {
                "PX4 Collision-Prevention-style: caps the velocity toward obstacles, never routes around"
            }
        }
    }

    /// The planner of a name, if there is one.
    ///
    /// ```
    /// use escapefield_onboard::planner::PlannerKind;
    /// assert_eq!(PlannerKind::from_name("dapf"), Some(PlannerKind::Dapf));
    /// assert_eq!(PlannerKind::from_name("Escape"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.iter().copied().find(|k| k.name() == name)
    }
}

/// The suffix that names a planner flown alone, without the braking
/// guarantee, whatever the scenario's `[shield]` table says (`apf:bare`).
pub const BARE_SUFFIX: &str = ":bare";

/// A planner as the command line names it: its kind, and whether it flies
/// alone (`NAME:bare`) or as the scenario's `[shield]` table says (a plain
/// `NAME`: under the braking guarantee where `enabled = true` or under
/// `bench --shield`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct PlannerChoice {
    /// The planner.
    pub kind: PlannerKind,
    /// Flown without the braking guarantee (`NAME:bare`).
    pub bare: bool,
}

impl PlannerChoice {
    /// The planner of a name, plain or with [`BARE_SUFFIX`], if there is one.
    ///
    /// ```
    /// use escapefield_onboard::planner::{PlannerChoice, PlannerKind};
    /// let c = PlannerChoice::from_name("apf:bare").unwrap();
    /// assert_eq!((c.kind, c.bare), (PlannerKind::Apf, true));
    /// assert!(!PlannerChoice::from_name("apf").unwrap().bare);
    /// assert_eq!(PlannerChoice::from_name("apf:shielded"), None);
    /// ```
    pub fn from_name(name: &str) -> Option<Self> {
        let (kind, bare) = match name.strip_suffix(BARE_SUFFIX) {
            Some(k) => (k, true),
            None => (name, false),
        };
        PlannerKind::from_name(kind).map(|kind| PlannerChoice { kind, bare })
    }

    /// The name it is given by: the planner's, with [`BARE_SUFFIX`] if bare.
    ///
    /// ```
    /// use escapefield_onboard::planner::{PlannerChoice, PlannerKind};
    /// let c = PlannerChoice { kind: PlannerKind::Escape, bare: true };
    /// assert_eq!(c.name(), "escape:bare");
    /// ```
    pub fn name(&self) -> String {
        if self.bare {
            format!("{}{BARE_SUFFIX}", self.kind.name())
        } else {
            self.kind.name().to_string()
        }
    }
}

impl From<PlannerKind> for PlannerChoice {
    /// The plain name: flown as the scenario's `[shield]` table says.
    fn from(kind: PlannerKind) -> Self {
        PlannerChoice { kind, bare: false }
    }
}

impl std::fmt::Display for PlannerChoice {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.name())
    }
}

impl std::fmt::Display for PlannerKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}
