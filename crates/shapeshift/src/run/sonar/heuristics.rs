//! The sonar robot's control heuristics: its margins beside the memory's blur, looks, scans, probes.

use serde::{Deserialize, Serialize};

#[cfg(doc)]
use super::SonarOptions;
#[cfg(doc)]
use crate::{perception::SonarMemory, planning::planner::Planner};

/// How the sonar robot's main control module works round what its memory cannot tell it:
/// the margins it plans with beside the memory's blur, when it changes configuration, and
/// when it stops to look, scan or probe. These are choices of control, not properties of
/// the robot or its sensors (those are the other fields of [`SonarOptions`]). The
/// `[heuristics]` table of a sonar options file; defaults in each field's doc.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SonarHeuristics {
    /// The planner's `widen_margin` is raised to at least this, metres: the robot changes
    /// back to a wider configuration only where that one fits with this much to spare. The
    /// widths the memory measures flicker by centimetres from plan to plan as arcs come and
    /// go, and each change of configuration costs seconds standing. At most 2. Default 0.25.
    pub widen_margin: f64,
    /// After a change of configuration the robot widens again only once it has travelled
    /// this far, metres: each configuration carries its rangers elsewhere and measures the
    /// same gap a little differently, so the choice could otherwise flip back and forth on
    /// the spot. Default 0.5.
    pub widen_after: f64,
    /// When the robot finds itself closer than the safety margin to what it senses (the
    /// estimate drifted, or new returns landed beside it), it may still move without coming
    /// closer, down to this margin, metres ([`Planner::set_recovery`]); the body route keeps
    /// down to it where it cannot keep [`SonarOptions::route_margin`]. Without it the robot
    /// would stand still wherever the memory's spill came within the safety margin. At
    /// most 1. Default 0.03.
    pub recovery_margin: f64,
    /// The planner keeps a gap open for routing when its narrowest configuration fits it
    /// measured this much wider ([`Planner::set_gap_allowance`]), metres: the memory's arcs
    /// leave 3-6 cm of spill beside each edge of a gap, hits within the free sectors'
    /// tolerance of the edge's corner that no cone can prove free, so a 0.65 m channel
    /// measures at most about 0.55 m, where Table 1 wants 0.56 m for L. The allowance
    /// covers that spill (the upper end of it), so a gap is not closed for routing by the
    /// memory's own blur. Table 1's choice of configuration stays on the measured width:
    /// with the allowance there too, a wide configuration would be chosen for a passage it
    /// fits only by the allowance, and graze its walls. At most 0.5. Default 0.06.
    pub gap_allowance: f64,
    /// At each plan the robot's own footprint (its disc, or its body's rectangle when it
    /// plans with the bodies), shrunk by this margin, is marked free in the memory
    /// ([`SonarMemory::clear_disc`], [`SonarMemory::clear_rect`]), metres; `None`: not. The
    /// robot stands there, so what the memory holds there is arcs' spill or drift; the
    /// margin leaves alone what lies at the footprint's edge, where the estimate's drift
    /// makes that unsure. 0 to 1. Default `Some(0.05)`.
    pub footprint_margin: Option<f64>,
    /// Penalty per radian of heading change of a move ([`Planner::set_turn_weight`]): a
    /// robot on tracks stops and turns in place to change direction (past
    /// [`SonarHeuristics::look_turn_deg`] it also stops to look), so it should not zigzag
    /// as the memory's obstacles shift from plan to plan. Small beside one step's gain in
    /// attraction (`w2 * step`, 0.6 to 0.9), so it only settles near-ties. Default 0.15.
    pub turn_weight: f64,
    /// A planned step more than this off the heading is preceded by a turn in place and a
    /// look, degrees: the rangers leave the diagonals blind, so a robot on tracks moves only
    /// where its front rangers have just looked. Default 20.
    pub look_turn_deg: f64,
    /// How long the robot looks after such a turn before planning again, seconds: one
    /// firing cycle of the rangers and a little, so that each has fired along the new
    /// heading. Positive. Default 0.2.
    pub look_time: f64,
    /// Look around (a full turn in place) when no move is possible, at most once per this
    /// many metres of travel (or per 20 s): the turn lets the front rangers see through gaps
    /// that the cones could not resolve from afar, and clears phantoms from the blind spots
    /// beside the robot, but from the same place a second turn sees what the first did.
    /// Default 1.0.
    pub look_around_every: f64,
    /// Scan a suspected gap: when the planner will not head for its aim (the target or the
    /// escape's via-point: no move, a change of configuration, or a move more than 75
    /// degrees off its bearing) and something the memory holds lies within this distance
    /// toward it (within 25 degrees of the bearing), the robot first turns in place to point
    /// each front ranger in turn at it and looks ([`SonarHeuristics::scan_look`] each). The
    /// two front rangers face forward from the front corners and cannot see the middle
    /// ahead of the robot closer than `half_width / tan(half cone)` (1.7 m for T); a phantom
    /// there (two returns from a gap's edges whose arcs meet in its middle) would close the
    /// gap for good. Metres, 0 to 10; `None`: no scans. Default `None` (off: the scans open
    /// more narrow gaps, but the turns in place they cost near walls keep the robot longer
    /// in traps and bring it closer to walls).
    pub scan_range: Option<f64>,
    /// At most one scan per this many metres of travel (a probe counts as one): from about
    /// the same place a second scan sees what the first did. Default 1.0.
    pub scan_every: f64,
    /// How long the robot looks at each scan or probe heading, seconds: two firings of each
    /// ranger and a little, as two readings in a row without echo clear a cone. Default 0.35.
    pub scan_look: f64,
    /// Look at a suspected gap: when the planner finds a gap that some configuration fits,
    /// whose middle is toward the target and within this distance, with the robot in front
    /// of it (within [`SonarHeuristics::probe_front_deg`] of its normal), and no cone has
    /// looked through it lately (the cell just beyond its middle was in no carved sector for
    /// 30 s), the robot stops, points each front ranger in turn at the gap's middle and
    /// looks ([`SonarHeuristics::scan_look`] each); each gap once a minute. The memory's
    /// walls have holes where no ranger looked, and the arcs of returns from a gap's edges
    /// narrow it: a look from this close (a 30-degree cone is 0.75 m wide at 1.4 m) fills a
    /// hole or shows the gap. Metres, 0 to 10; `None`: never. Default `Some(1.4)`.
    pub probe_range: Option<f64>,
    /// A gap is probed ([`SonarHeuristics::probe_range`]) only with the robot within this
    /// many degrees of the gap's normal: seen from farther aside the opening is
    /// foreshortened, and a cone pointed at its middle meets its edges. Default 60.
    pub probe_front_deg: f64,
}

impl Default for SonarHeuristics {
    fn default() -> Self {
        SonarHeuristics {
            widen_margin: 0.25,
            widen_after: 0.5,
            recovery_margin: 0.03,
            gap_allowance: 0.06,
            footprint_margin: Some(0.05),
            turn_weight: 0.15,
            look_turn_deg: 20.0,
            look_time: 0.2,
            look_around_every: 1.0,
            scan_range: None,
            scan_every: 1.0,
            scan_look: 0.35,
            probe_range: Some(1.4),
            probe_front_deg: 60.0,
        }
    }
}

impl SonarHeuristics {
    /// Problems with the values, one message each, keys prefixed `heuristics.` (empty when
    /// all is well).
    pub fn problems(&self) -> Vec<String> {
        const P: &str = "heuristics.";
        let mut out = Vec::new();
        crate::validate::require_positive(&mut out, P, &[("look_time", self.look_time)]);
        crate::validate::require_non_negative(
            &mut out,
            P,
            &[
                ("recovery_margin", self.recovery_margin),
                ("gap_allowance", self.gap_allowance),
                ("widen_margin", self.widen_margin),
                ("widen_after", self.widen_after),
                ("turn_weight", self.turn_weight),
                ("look_turn_deg", self.look_turn_deg),
                ("look_around_every", self.look_around_every),
                ("scan_every", self.scan_every),
                ("probe_front_deg", self.probe_front_deg),
                ("scan_look", self.scan_look),
            ],
        );
        crate::validate::require_at_most(
            &mut out,
            P,
            &[
                ("recovery_margin", self.recovery_margin, 1.0, " m"),
                ("gap_allowance", self.gap_allowance, 0.5, " m"),
                ("widen_margin", self.widen_margin, 2.0, " m"),
            ],
        );
        // the ranges of the robot's looks and of the footprint it clears
        let ranged = [
            ("scan_range", self.scan_range, 0.0, 10.0),
            ("probe_range", self.probe_range, 0.0, 10.0),
            ("footprint_margin", self.footprint_margin, 0.0, 1.0),
        ];
        for (k, v, lo, hi) in ranged {
            if let Some(v) = v {
                if !(v.is_finite() && v >= lo && v <= hi) {
                    out.push(format!("{P}{k} must be in [{lo}, {hi}] m, got {v}"));
                }
            }
        }
        out
    }
}
