//! Sonar perception in the paper's control architecture: main control, motor control and
//! sensor feedback modules exchanging CAN messages over a simulated bus.
//!
//! # Modules
//!
//! * **Main control module** ([`MainControl`], node 0): pose estimate, sonar memory,
//!   planning, configuration choice, escapes. It sees the robot only through the frames it
//!   receives and acts only through the frames it sends: it holds no reference to the
//!   drive, the sensors or the world's obstacles (it knows the arena's bounds and the
//!   robot's own geometry).
//! * **Motor control module** (node 1): the tracked drive of [`crate::sensing::drive`] with its
//!   acceleration limits and turning in place, the track odometer, and the configuration
//!   mechanism ([`TransformTimes`]). Takes `WheelSpeedCommand`, `ConfigurationCommand`
//!   and `EmergencyStop`; reports `WheelOdometry` and `ConfigurationStatus` every tick.
//! * **Sensor feedback modules**: the ultrasonic controller (node 2: six rangers, one
//!   `SonarReading` per return) and the navigation sensors (node 3: `CompassHeading`,
//!   `GpsFix`, `Inclination`), on the schedules of [`crate::sensing::sensors`].
//!
//! Every node sends a `Heartbeat` once a second. The harness ([`run_sonar_with`]) moves
//! the true robot, polls the sensors at the true pose, and passes frames between the
//! nodes through [`SimBus`] (arbitration, transmission time, latency): each frame goes to
//! the nodes whose acceptance filter takes its identifier (commands to the motor module,
//! everything else to the main module). A hardware adapter implementing [`CanBus`] could
//! replace the simulated bus; the message table is in [`crate::sensing::can`].
//!
//! # Time
//!
//! One tick is [`SonarOptions::tick`] (50 ms, the rangers' firing slot). At each tick `t`
//! the motor module brings the drive to `t` (applying each command at its delivery time)
//! and reports; the sensor modules report what fell due; the main module runs at
//! `t + 2 ms` (every frame sent at `t` has arrived by then) and sends its commands.
//!
//! # The main control module's loop
//!
//! Pose: odometry, GPS and compass go into the [`PoseEstimator`] (never raw GPS). The
//! sonar memory and the tracking of planned steps use a *local* frame: odometry distances
//! along the estimated heading, which is smooth (no GPS jumps) and drifts only slowly; the
//! planner gets the estimate and the memory shifted by `estimate - local`.
//!
//! Each return goes into the [`SonarMemory`] from the ranger's mount at the local pose.
//! Every control period (`PlannerParams::dt`) the module plans one step with
//! [`Planner::step_sensed`] on the memory's obstacles inside the visibility field (field,
//! gaps, Table 1, routes: all on what the sonar saw), then:
//!
//! * a change of configuration: brake to a stop, plan again there, and if the change is
//!   still wanted send `ConfigurationCommand` and wait, standing, until
//!   `ConfigurationStatus` reports it done;
//! * a step more than [`SonarHeuristics::look_turn_deg`] off the heading: brake, turn
//!   in place toward it, wait [`SonarHeuristics::look_time`] so the front rangers look
//!   that way, then plan again (the rangers leave the diagonals blind; a robot on tracks
//!   moves only where it has just looked);
//! * otherwise follow the step with [`track_to`] until the next period.
//!
//! When trapped (no move, no progress, oscillation: [`crate::planning::escape::TrapDetector`]) the
//! robot first looks around (a full turn in place, which lets the front rangers see
//! through gaps that the cones could not resolve from afar, and clears phantoms from its
//! blind spots); if that does not help, the local-minimum escape of [`crate::planning::escape`]
//! runs on the same memory (its obstacles within `memory_radius`, recalled over
//! `recall_lifetime`, less those the robot's body has passed through:
//! [`MainControl::escape_obstacles`]), with the GA's trail kept free of loops (in the
//! odometry frame, as the memory is) and its cost-to-go at the widest configuration's
//! clearance. While the cost-to-go guides, only oscillation counts as trapped again, as
//! in [`crate::run::oracle`]: getting round a trap means going away from the target.
//!
//! Before it acts on a gap that no cone has looked through lately, toward the target and
//! within [`SonarHeuristics::probe_range`], the robot stops and points each front ranger
//! at the gap's middle (on by default): a hole in the memory's wall gets filled, a real
//! gap gets measured. With [`SonarHeuristics::scan_range`] set, before it turns away from
//! its aim the robot also points each front ranger at what blocks the way and looks (off
//! by default). These and the other control heuristics are [`SonarOptions::heuristics`].
//!
//! # On the body route
//!
//! With [`SonarOptions::body_route`] on and the run's route mode body, the module drives
//! the oracle mode's [`Navigator`] instead of the field step, through
//! [`Navigator::step_memory`]: at each plan it hands the navigator the whole memory's
//! obstacles (recalled over `recall_lifetime`, in the estimate's frame, less what lies
//! within the recovery margin of the body where it stands and what the body's trail went
//! through), and carries out the command it gets back: a change of configuration standing,
//! a turn in place (and a look, when it is larger than
//! [`SonarHeuristics::look_turn_deg`]), or a drive straight to the next pose with
//! [`track_to`] (backing up where the path does). A
//! command is carried out to its end before the navigator is asked again, unless what the
//! memory holds now lies across the rest of a drive (then the robot stops and the route is
//! planned again). The route keeps [`SonarOptions::route_margin`]; where the robot stands
//! closer, it keeps what there is, down to the recovery margin. When the navigator finds
//! no path, the module tries the recovery margin (for 2 m of travel: a narrow gap whose
//! edges the memory's spill narrows), then the memory's recent hits only (2 m too: a way
//! closed by spill seen long ago), then looks around and plans again, and gives up after
//! six plans in a row without a path. The recovery margin comes first because forgetting
//! is the riskier fallback: a wall seen long ago whose recent echoes have gaps shows
//! holes that are not there, and the robot goes to try each one.
//!
//! A command is refused while the body it moves would newly reach cells no ranger has
//! looked through (and the robot never stood on) near what the memory holds: a change to
//! a wider or longer configuration standing (the narrower body's side rangers face
//! sideways from its own sides and cover next to nothing of the strip the wider sides
//! take), or a drive to the next pose (a stretch of wall that gave no echo is a hole in
//! the memory that the route would take). Those cells are obstacles to the route until a
//! cone looks through them, the robot stands on them or it has travelled 1 m, and the
//! route plans again (round them, or changing body where it has looked); when no path
//! avoids them they are dropped, and nothing is refused so until the robot has travelled
//! 1 m.
//!
//! # Safety
//!
//! The memory is partial and the pose is an estimate, so sonar mode keeps a larger
//! clearance: `safety_margin` is raised to [`SonarOptions::safety_margin`] (0.09 m: the
//! estimate's drift between readings, range noise, tracking error and the arcs' bulge;
//! the true clearance is what the auditor checks). The rangers are mounted on the
//! collision disc ([`SonarOptions::mounts_on_disc`]), the visibility field is a square
//! around the robot ([`SonarOptions::field`]), moves pay for turning
//! ([`SonarHeuristics::turn_weight`]), and the robot widens again only some way on from a
//! change ([`SonarHeuristics::widen_after`]).
//!
//! # Record
//!
//! A step per plan (the *true* pose, from the drive), a step at the same pose when a
//! change of configuration completes (its `t` later by the change's duration), and the
//! final pose. With [`SonarOptions::record_sensors`] the record also carries, per step,
//! the pose estimate and the sonar returns up to the next step.

mod heuristics;
mod main_control;
mod motor;
mod options;
mod sim;

pub use heuristics::SonarHeuristics;
pub use main_control::{body_route_navigator, MainControl, MainEvent, ACTIVITIES, ACTIVITY_NAMES};
pub use options::{noise_name, sensing_body, Perception, SonarOptions, MAX_MEMORY_CELLS, MAX_TIME_LIMIT};
pub use sim::{node, run_sonar, run_sonar_with, SonarRun, SonarSim};

#[cfg(doc)]
use crate::{
    perception::SonarMemory,
    planning::planner::Planner,
    run::navigator::Navigator,
    sensing::can::{CanBus, SimBus},
    sensing::drive::{track_to, TransformTimes},
    sensing::sensors::PoseEstimator,
};
