//! Gestural control of a simulated robot ([G] §IV-D, [S] §6.3): the lab task (carry a beaker
//! to the arm, the arm adds a reagent, drive back) in three control modes, driven by scripted
//! users whose every gesture is generated, spotted and recognised (misrecognitions included).
//!
//! * Commands: the papers' eight, mapped from the lexicon in [S]'s order (up = change mode,
//!   down = arm action, right = forward, left = backward, clockwise = turn left,
//!   counter-clockwise = turn right, S = stop, Z = enable arm; [G]'s (a)-(h) order would map
//!   "down" to change mode although its text says "upward" switches modes). [`CommandMap`]
//!   is configurable.
//! * Modes: discrete (every command moves a fixed 0.2 m or 15 degrees), continuous (a motion
//!   runs at 0.15 m/s or 10 deg/s until stop or another command), hybrid (both; the
//!   change-mode gesture toggles, starting continuous). The notes' values [C] but the turn
//!   rate: at the notes' 30 deg/s a turn lasts at least one stop gesture (about 2.5 s here),
//!   75 degrees, and continuous users could never aim at the station.
//! * Robots: a unicycle base (x, y, heading) and an arm state machine (idle -> enabled ->
//!   pouring -> done; "arm action" without "enable arm" does nothing).
//! * Scripted user: decides from what they see, performs the gesture (its duration is the
//!   generated recording's), and the command lands when the spotter has seen the rest after
//!   it. In continuous mode the user starts the stop gesture early by their own typical
//!   gesture duration, and ends a turn with the forward gesture itself (any command replaces
//!   the running motion; a stop and then a forward gesture cost one gesture more, which made
//!   continuous slower than hybrid); a target less than 1 m behind is reached by driving
//!   backward instead of turning round (a motion lasts at least the gesture that stops it, so
//!   slow users overshot and turned round again and again: two runs of 125 did not finish in
//!   900 s); a command that comes out wrong is corrected by the next decision.
//!   Hybrid users drive continuously and switch to discrete steps within 0.6 m of a target
//!   (the papers' advice).
//!
//! The layout (station 3.2 m ahead and 1.2 m to the left, tolerance 0.3 m), the pouring time
//! (20 s) and the user's decision time (0.6-1.2 s) are choices [C]; the papers give only the
//! mean completion times (241.8, 134.7, 169.6 s). This room simulates; it sends nothing to
//! real robots.

use crate::error::{GestureError, Result, check_count};
use crate::lexicon::{Gesture, LexiconConfig, Sample, generate_sample};
use crate::protocol::{Pipeline, ProtocolConfig};
use crate::recogniser::Method;
use seeded::Stream;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// A robot command.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Command {
    /// Toggle discrete / continuous (hybrid mode).
    ChangeMode,
    /// Start the arm's action (add the reagent).
    ArmAction,
    /// Drive forward.
    Forward,
    /// Drive backward.
    Backward,
    /// Turn left (counter-clockwise seen from above).
    TurnLeft,
    /// Turn right.
    TurnRight,
    /// Stop the base.
    Stop,
    /// Enable the arm.
    EnableArm,
}

/// Which gesture issues which command.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CommandMap(pub BTreeMap<Gesture, Command>);

impl Default for CommandMap {
    fn default() -> Self {
        Self(BTreeMap::from([
            (Gesture::Up, Command::ChangeMode),
            (Gesture::Down, Command::ArmAction),
            (Gesture::Right, Command::Forward),
            (Gesture::Left, Command::Backward),
            (Gesture::Clockwise, Command::TurnLeft),
            (Gesture::CounterClockwise, Command::TurnRight),
            (Gesture::S, Command::Stop),
            (Gesture::Z, Command::EnableArm),
        ]))
    }
}

impl CommandMap {
    /// The gesture that issues `command`, if any.
    pub fn gesture_for(&self, command: Command) -> Option<Gesture> {
        self.0.iter().find(|(_, c)| **c == command).map(|(g, _)| *g)
    }
}

/// Control mode of the base.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControlMode {
    /// Fixed increments.
    Discrete,
    /// Run until stopped.
    Continuous,
    /// Both, toggled by the change-mode command.
    Hybrid,
}

/// The three modes, in the papers' order.
pub const MODES: [ControlMode; 3] = [
    ControlMode::Discrete,
    ControlMode::Continuous,
    ControlMode::Hybrid,
];

impl ControlMode {
    /// Id in results.
    pub fn id(self) -> &'static str {
        match self {
            ControlMode::Discrete => "discrete",
            ControlMode::Continuous => "continuous",
            ControlMode::Hybrid => "hybrid",
        }
    }

    /// The papers' mean task completion time (s).
    pub fn paper_s(self) -> f64 {
        match self {
            ControlMode::Discrete => 241.8,
            ControlMode::Continuous => 134.7,
            ControlMode::Hybrid => 169.6,
        }
    }
}

/// Robot and task parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotConfig {
    /// Discrete step (m).
    pub step_m: f64,
    /// Discrete turn (rad).
    pub step_rad: f64,
    /// Continuous speed (m/s).
    pub speed_mps: f64,
    /// Continuous turn rate (rad/s).
    pub turn_rad_s: f64,
    /// Simulation step (s).
    pub dt_s: f64,
    /// The arm's action (s).
    pub pour_s: f64,
    /// Where the beaker must be brought (m, base frame at start: x ahead, y left).
    pub station_m: [f64; 2],
    /// How close counts as there (m).
    pub tolerance_m: f64,
    /// Hybrid users switch to discrete steps this close to a target (m).
    pub near_m: f64,
    /// Continuous users back up to a target behind them that is this close instead of
    /// turning round (m).
    #[serde(default = "default_reverse_m")]
    pub reverse_m: f64,
    /// A run that takes longer has failed (s).
    pub max_time_s: f64,
    /// Gesture to command.
    pub commands: CommandMap,
}

impl Default for RobotConfig {
    fn default() -> Self {
        Self {
            step_m: 0.2,
            step_rad: 15f64.to_radians(),
            speed_mps: 0.15,
            turn_rad_s: 10f64.to_radians(),
            dt_s: 0.05,
            pour_s: 20.0,
            station_m: [3.2, 1.2],
            tolerance_m: 0.3,
            near_m: 0.6,
            reverse_m: 1.0,
            max_time_s: 900.0,
            commands: CommandMap::default(),
        }
    }
}

fn default_reverse_m() -> f64 {
    1.0
}

/// What the base is doing.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Motion {
    Still,
    /// Linear (+1 forward, -1 backward) with metres left (infinite: continuous).
    Drive(f64, f64),
    /// Angular (+1 left) with radians left.
    Turn(f64, f64),
}

/// The arm.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Arm {
    Idle,
    Enabled,
    Pouring(f64),
    Done,
}

/// Base pose, motion, arm, and the hybrid sub-mode.
#[derive(Clone, Debug, PartialEq)]
struct World {
    x: f64,
    y: f64,
    heading: f64,
    motion: Motion,
    arm: Arm,
    discrete: bool,
}

fn wrap(angle: f64) -> f64 {
    (angle + PI).rem_euclid(2.0 * PI) - PI
}

impl World {
    fn new(mode: ControlMode) -> Self {
        Self {
            x: 0.0,
            y: 0.0,
            heading: 0.0,
            motion: Motion::Still,
            arm: Arm::Idle,
            discrete: mode == ControlMode::Discrete,
        }
    }

    /// Advances the unicycle and the arm by `dt`.
    fn step(&mut self, c: &RobotConfig, dt: f64) {
        match self.motion {
            Motion::Still => {}
            Motion::Drive(dir, left) => {
                let d = (c.speed_mps * dt).min(left);
                self.x += dir * d * self.heading.cos();
                self.y += dir * d * self.heading.sin();
                self.motion = if left - d <= 1e-12 {
                    Motion::Still
                } else {
                    Motion::Drive(dir, left - d)
                };
            }
            Motion::Turn(dir, left) => {
                let a = (c.turn_rad_s * dt).min(left);
                self.heading = wrap(self.heading + dir * a);
                self.motion = if left - a <= 1e-12 {
                    Motion::Still
                } else {
                    Motion::Turn(dir, left - a)
                };
            }
        }
        if let Arm::Pouring(left) = self.arm {
            self.arm = if left <= dt {
                Arm::Done
            } else {
                Arm::Pouring(left - dt)
            };
        }
    }

    /// Applies a recognised command.
    fn apply(&mut self, command: Command, mode: ControlMode, c: &RobotConfig) {
        let (drive, turn) = if self.discrete {
            (c.step_m, c.step_rad)
        } else {
            (f64::INFINITY, f64::INFINITY)
        };
        match command {
            Command::ChangeMode if mode == ControlMode::Hybrid => {
                self.discrete = !self.discrete;
                self.motion = Motion::Still;
            }
            Command::ChangeMode => {}
            Command::Forward => self.motion = Motion::Drive(1.0, drive),
            Command::Backward => self.motion = Motion::Drive(-1.0, drive),
            Command::TurnLeft => self.motion = Motion::Turn(1.0, turn),
            Command::TurnRight => self.motion = Motion::Turn(-1.0, turn),
            Command::Stop => self.motion = Motion::Still,
            Command::EnableArm if self.arm == Arm::Idle => self.arm = Arm::Enabled,
            Command::ArmAction if self.arm == Arm::Enabled => self.arm = Arm::Pouring(c.pour_s),
            Command::EnableArm | Command::ArmAction => {}
        }
    }

    fn distance_to(&self, p: [f64; 2]) -> f64 {
        (p[0] - self.x).hypot(p[1] - self.y)
    }

    fn bearing_error(&self, p: [f64; 2]) -> f64 {
        wrap((p[1] - self.y).atan2(p[0] - self.x) - self.heading)
    }
}

/// One scripted user: a subject of the lexicon, who knows how long their gestures take.
struct User<'a> {
    subject: usize,
    lexicon: &'a LexiconConfig,
    typical_s: BTreeMap<Gesture, f64>,
    decision_s: f64,
    performed: usize,
}

impl User<'_> {
    /// A new performance of `gesture` (a repetition index no protocol uses).
    fn perform(&mut self, gesture: Gesture) -> Result<Sample> {
        self.performed += 1;
        generate_sample(self.lexicon, gesture, self.subject, 10_000 + self.performed)
    }
}

fn motion_duration_s(s: &Sample) -> f64 {
    (s.motion_frames.1 - s.motion_frames.0) as f64 / s.trajectory.rate_hz
}

/// What the user wants next, seeing `w`, heading for `target`.
fn want(
    w: &World,
    target: [f64; 2],
    mode: ControlMode,
    c: &RobotConfig,
    user: &User,
) -> Option<Command> {
    let d = w.distance_to(target);
    let e = w.bearing_error(target);
    // A continuous user backs up to a close target behind them; `e_drive` is the bearing
    // error seen along the way the base will drive.
    let reverse = !w.discrete && d < c.reverse_m && e.abs() > PI / 2.0;
    let (drive, e_drive) = if reverse {
        (Command::Backward, wrap(e - PI))
    } else {
        (Command::Forward, e)
    };
    let arrived = d <= c.tolerance_m * 0.75;
    let typical = |g: Option<Gesture>| {
        g.and_then(|g| user.typical_s.get(&g))
            .copied()
            .unwrap_or(2.0)
    };
    // From the moment a command lands, the quickest stop lands a decision, a stop gesture and
    // the spotter's rest run later.
    let lead_s = |command| user.decision_s + typical(c.commands.gesture_for(command)) + 0.35;
    let (stop_lead_s, drive_lead_s) = (lead_s(Command::Stop), lead_s(drive));
    // The smallest continuous turn is the turn rate times that lead: a user does not try
    // to correct a heading error below half of it.
    let heading_tolerance = if w.discrete {
        c.step_rad / 2.0
    } else {
        (0.5 * c.turn_rad_s * stop_lead_s).max(4f64.to_radians())
    };
    let heading_ok = e_drive.abs() <= heading_tolerance;
    if mode == ControlMode::Hybrid {
        let near = d < c.near_m;
        if near != w.discrete && !arrived {
            return Some(Command::ChangeMode);
        }
    }
    if w.discrete {
        if w.motion != Motion::Still {
            return None;
        }
        if arrived {
            return None;
        }
        return Some(if !heading_ok {
            if e_drive > 0.0 {
                Command::TurnLeft
            } else {
                Command::TurnRight
            }
        } else {
            Command::Forward
        });
    }
    // Continuous: start the next gesture early enough that it lands on time.
    match w.motion {
        // A turn is ended by the drive command itself (any command replaces the running
        // motion), timed to land when the heading is right; a user who has arrived stops.
        Motion::Turn(dir, _) => {
            let remaining = dir * e_drive;
            let (end, lead_s) = if arrived {
                (Command::Stop, stop_lead_s)
            } else {
                (drive, drive_lead_s)
            };
            (remaining <= c.turn_rad_s * (lead_s - user.decision_s)).then_some(end)
        }
        Motion::Drive(dir, _) => {
            let along = dir * (d * e.cos());
            let off_course = if dir > 0.0 { e } else { wrap(e - PI) };
            if along <= c.speed_mps * (stop_lead_s - user.decision_s)
                || off_course.abs() > 2.0 * heading_tolerance.max(10f64.to_radians())
            {
                Some(Command::Stop)
            } else {
                None
            }
        }
        Motion::Still if arrived => None,
        Motion::Still if !heading_ok => Some(if e_drive > 0.0 {
            Command::TurnLeft
        } else {
            Command::TurnRight
        }),
        Motion::Still => Some(drive),
    }
}

/// The result of one run of the task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskRun {
    /// Control mode id.
    pub mode: String,
    /// Subject.
    pub subject: usize,
    /// Run index.
    pub run: usize,
    /// Completion time (s); `max_time_s` when it failed.
    pub time_s: f64,
    /// Gestures performed.
    pub gestures: usize,
    /// Gestures recognised as another command than meant.
    pub misrecognitions: usize,
    /// Whether the task was completed in time.
    pub completed: bool,
}

/// Runs the lab task once.
fn run_task(
    mode: ControlMode,
    c: &RobotConfig,
    user: &mut User,
    pipeline: &Pipeline,
    rng: &mut Stream,
    run: usize,
) -> Result<TaskRun> {
    let mut w = World::new(mode);
    let mut t = 0.0;
    let (mut gestures, mut wrong) = (0, 0);
    let home = [0.0, 0.0];
    let mut at_station = false;
    while t < c.max_time_s {
        let target = if at_station { home } else { c.station_m };
        let arrived = w.distance_to(target) <= c.tolerance_m && w.motion == Motion::Still;
        if !at_station && arrived {
            let next = match w.arm {
                Arm::Idle => Some(Command::EnableArm),
                Arm::Enabled => Some(Command::ArmAction),
                Arm::Pouring(_) => None,
                Arm::Done => {
                    at_station = true;
                    continue;
                }
            };
            if let Some(command) = next {
                let (g, ok) = issue(command, c, user, pipeline, rng, &mut w, mode, &mut t)?;
                gestures += g;
                wrong += usize::from(!ok);
            } else {
                advance(&mut w, c, c.dt_s, &mut t);
            }
            continue;
        }
        if at_station && arrived {
            return Ok(TaskRun {
                mode: mode.id().to_owned(),
                subject: user.subject,
                run,
                time_s: t,
                gestures,
                misrecognitions: wrong,
                completed: true,
            });
        }
        match want(&w, target, mode, c, user) {
            Some(command) => {
                let (g, ok) = issue(command, c, user, pipeline, rng, &mut w, mode, &mut t)?;
                gestures += g;
                wrong += usize::from(!ok);
            }
            None => advance(&mut w, c, c.dt_s, &mut t),
        }
    }
    Ok(TaskRun {
        mode: mode.id().to_owned(),
        subject: user.subject,
        run,
        time_s: c.max_time_s,
        gestures,
        misrecognitions: wrong,
        completed: false,
    })
}

fn advance(w: &mut World, c: &RobotConfig, duration: f64, t: &mut f64) {
    let mut left = duration;
    while left > 1e-12 {
        let dt = left.min(c.dt_s);
        w.step(c, dt);
        left -= dt;
        *t += dt;
    }
}

/// The user decides, performs the gesture for `command` (the world moves meanwhile), and the
/// recognised command is applied. Returns (1, whether it was the intended command).
#[allow(clippy::too_many_arguments)]
fn issue(
    command: Command,
    c: &RobotConfig,
    user: &mut User,
    pipeline: &Pipeline,
    rng: &mut Stream,
    w: &mut World,
    mode: ControlMode,
    t: &mut f64,
) -> Result<(usize, bool)> {
    let gesture = c
        .commands
        .gesture_for(command)
        .ok_or_else(|| GestureError::Unknown {
            kind: "command without a gesture",
            name: format!("{command:?}"),
            known: "every command needs a gesture in the map".to_owned(),
        })?;
    let sample = user.perform(gesture)?;
    // Decide, perform, then the spotter's rest run (10 frames) closes the segment.
    let latency = user.decision_s + motion_duration_s(&sample) + 10.0 / sample.trajectory.rate_hz;
    advance(w, c, latency, t);
    let said = pipeline.recognise(&sample.trajectory, rng)?;
    let recognised = c.commands.0.get(&said).copied();
    if let Some(r) = recognised {
        w.apply(r, mode, c);
    }
    Ok((1, recognised == Some(command)))
}

/// Who runs the task, how often, and with which recogniser.
#[derive(Clone, Debug, PartialEq)]
pub struct StudyConfig {
    /// Data set (profiles of the users, seed).
    pub protocol: ProtocolConfig,
    /// Users: subject indices (the recogniser is trained on every other subject).
    pub users: Vec<usize>,
    /// Runs per user and mode.
    pub runs: usize,
    /// Recogniser.
    pub method: Method,
    /// Robot and task.
    pub robot: RobotConfig,
}

impl StudyConfig {
    /// The papers' study: 5 users (3 able-bodied, 2 impaired: subjects 0, 1, 2, 8, 9) x 5
    /// runs per mode, CONDENSATION.
    pub fn paper() -> Self {
        Self {
            protocol: ProtocolConfig::paper(crate::protocol::Protocol::CrossValidation),
            users: vec![0, 1, 2, 8, 9],
            runs: 5,
            method: Method::Condensation,
            robot: RobotConfig::default(),
        }
    }
}

/// Completion times of one mode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModeSummary {
    /// Mode id.
    pub mode: String,
    /// Mean completion time (s).
    pub mean_s: f64,
    /// Standard deviation (s).
    pub sd_s: f64,
    /// The papers' mean (s).
    pub paper_s: f64,
    /// Mean gestures per run.
    pub gestures: f64,
    /// Mean misrecognised gestures per run.
    pub misrecognitions: f64,
    /// Runs that did not finish in time.
    pub failed: usize,
}

/// The study's results.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StudyResults {
    /// Per mode.
    pub modes: Vec<ModeSummary>,
    /// Every run.
    pub runs: Vec<TaskRun>,
    /// Robot and task parameters.
    pub robot: RobotConfig,
    /// Root seed.
    pub seed: u64,
}

fn summarise(mode: ControlMode, runs: &[TaskRun]) -> ModeSummary {
    let mine: Vec<&TaskRun> = runs.iter().filter(|r| r.mode == mode.id()).collect();
    let n = mine.len().max(1) as f64;
    let mean = mine.iter().map(|r| r.time_s).sum::<f64>() / n;
    let var = mine.iter().map(|r| (r.time_s - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    ModeSummary {
        mode: mode.id().to_owned(),
        mean_s: mean,
        sd_s: var.sqrt(),
        paper_s: mode.paper_s(),
        gestures: mine.iter().map(|r| r.gestures as f64).sum::<f64>() / n,
        misrecognitions: mine.iter().map(|r| r.misrecognitions as f64).sum::<f64>() / n,
        failed: mine.iter().filter(|r| !r.completed).count(),
    }
}

/// Runs the lab task for every user, mode and run.
pub fn run_study(config: &StudyConfig) -> Result<StudyResults> {
    check_count("runs", config.runs, 1, 1000, "1 to 1000")?;
    if config.users.is_empty() {
        return Err(GestureError::Empty {
            what: "user list",
            needed: "name at least one subject",
        });
    }
    let lexicon = config.protocol.lexicon_config();
    lexicon.validate()?;
    let samples = crate::lexicon::generate(&lexicon)?;
    let mut runs = Vec::new();
    for &subject in &config.users {
        check_count(
            "user",
            subject,
            0,
            lexicon.subjects - 1,
            "a subject of the data set",
        )?;
        let train: Vec<&Sample> = samples.iter().filter(|s| s.subject != subject).collect();
        let pipeline = Pipeline::train(&train, config.method, &config.protocol)?;
        let typical_s: BTreeMap<Gesture, f64> = lexicon
            .gestures
            .iter()
            .map(|&g| generate_sample(&lexicon, g, subject, 0).map(|s| (g, motion_duration_s(&s))))
            .collect::<Result<_>>()?;
        let mut profile = Stream::new(lexicon.seed, &format!("gestures/robot/user/{subject}"));
        let decision_s = profile.uniform_in(0.6, 1.2);
        for mode in MODES {
            for run in 0..config.runs {
                let mut user = User {
                    subject,
                    lexicon: &lexicon,
                    typical_s: typical_s.clone(),
                    decision_s,
                    performed: 1000 * (run + 1) + 100 * mode as usize,
                };
                let mut rng = Stream::new(
                    lexicon.seed,
                    &format!("gestures/robot/{}/{subject}/{run}", mode.id()),
                );
                runs.push(run_task(
                    mode,
                    &config.robot,
                    &mut user,
                    &pipeline,
                    &mut rng,
                    run,
                )?);
            }
        }
    }
    Ok(StudyResults {
        modes: MODES.iter().map(|&m| summarise(m, &runs)).collect(),
        runs,
        robot: config.robot.clone(),
        seed: lexicon.seed,
    })
}

/// The study as Markdown.
pub fn markdown(r: &StudyResults) -> String {
    let mut out = String::from(
        "# Gestural robot control: the lab task\n\n| mode | mean s | sd s | paper s | gestures | \
         misrecognised | failed |\n|---|---|---|---|---|---|---|\n",
    );
    for m in &r.modes {
        out.push_str(&format!(
            "| {} | {:.1} | {:.1} | {:.1} | {:.1} | {:.2} | {} |\n",
            m.mode, m.mean_s, m.sd_s, m.paper_s, m.gestures, m.misrecognitions, m.failed
        ));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn discrete_steps_are_fixed_and_continuous_runs_until_stopped() {
        let c = RobotConfig::default();
        let mut w = World::new(ControlMode::Discrete);
        w.apply(Command::Forward, ControlMode::Discrete, &c);
        advance(&mut w, &c, 10.0, &mut 0.0);
        assert!((w.x - c.step_m).abs() < 1e-9 && w.motion == Motion::Still);
        let mut w = World::new(ControlMode::Continuous);
        w.apply(Command::TurnLeft, ControlMode::Continuous, &c);
        advance(&mut w, &c, 1.0, &mut 0.0);
        assert!((w.heading - c.turn_rad_s).abs() < 1e-9);
        w.apply(Command::Stop, ControlMode::Continuous, &c);
        advance(&mut w, &c, 1.0, &mut 0.0);
        assert!((w.heading - c.turn_rad_s).abs() < 1e-9);
    }

    #[test]
    fn the_arm_needs_enabling_and_modes_toggle_only_in_hybrid() {
        let c = RobotConfig::default();
        let mut w = World::new(ControlMode::Continuous);
        w.apply(Command::ArmAction, ControlMode::Continuous, &c);
        assert_eq!(w.arm, Arm::Idle);
        w.apply(Command::EnableArm, ControlMode::Continuous, &c);
        w.apply(Command::ArmAction, ControlMode::Continuous, &c);
        assert!(matches!(w.arm, Arm::Pouring(_)));
        advance(&mut w, &c, c.pour_s + 0.1, &mut 0.0);
        assert_eq!(w.arm, Arm::Done);
        w.apply(Command::ChangeMode, ControlMode::Continuous, &c);
        assert!(!w.discrete);
        let mut h = World::new(ControlMode::Hybrid);
        h.apply(Command::ChangeMode, ControlMode::Hybrid, &c);
        assert!(h.discrete);
    }

    #[test]
    fn a_continuous_user_backs_up_to_a_close_target_behind_and_turns_round_for_a_far_one() {
        let c = RobotConfig::default();
        let lexicon = LexiconConfig::default();
        let user = User {
            subject: 0,
            lexicon: &lexicon,
            typical_s: BTreeMap::new(),
            decision_s: 1.0,
            performed: 0,
        };
        let w = World::new(ControlMode::Continuous);
        let want_for = |target| want(&w, target, ControlMode::Continuous, &c, &user);
        assert_eq!(want_for([-0.6, 0.02]), Some(Command::Backward));
        assert_eq!(want_for([-0.6, 0.4]), Some(Command::TurnRight));
        assert_eq!(want_for([-3.0, 0.1]), Some(Command::TurnLeft));
        assert_eq!(want_for([0.6, 0.0]), Some(Command::Forward));
        let discrete = World::new(ControlMode::Discrete);
        let discrete_wants = want(&discrete, [-0.6, 0.02], ControlMode::Discrete, &c, &user);
        assert_eq!(discrete_wants, Some(Command::TurnLeft));
    }

    #[test]
    fn every_command_has_a_gesture() {
        let map = CommandMap::default();
        for c in [
            Command::ChangeMode,
            Command::ArmAction,
            Command::Forward,
            Command::Backward,
            Command::TurnLeft,
            Command::TurnRight,
            Command::Stop,
            Command::EnableArm,
        ] {
            assert!(map.gesture_for(c).is_some(), "{c:?}");
        }
    }
}
