//! The two tasks of the paper as data: room, floor, boxes, starts, goal and reward rule. What
//! differs between variable-friction and variable-mass pushing is only this config; the env is
//! shared. Every field is validated ([`TaskConfig::validate`]), naming the first one at fault.

use serde::{Deserialize, Serialize};

use crate::error::Error;
use crate::math::{check_range, DVec2, Range};
use crate::sim::Floor;
use crate::sim::RobotSpec;
use crate::sim::{BoxShape, Obstacle, Scene, MAX_BOXES};
use crate::sim::{Pose, Rect};
use crate::task::budget::BudgetRule;
use crate::task::cost::FixedBounds;

/// A box to push.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BoxSpec {
    /// Mass (kg).
    pub mass: f64,
    /// Footprint along the box's x axis (m).
    pub size_x: f64,
    /// Footprint along the box's y axis (m).
    pub size_y: f64,
    /// Start pose.
    pub start: Pose,
}

/// When an episode succeeds.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind", try_from = "RawGoal")]
pub enum Goal {
    /// The centre of box 0 is inside the region.
    Region {
        /// The region.
        region: Rect,
    },
    /// Exactly one box centre is outside the circle (about the robot's start unless `centre`).
    LeaveCircle {
        /// Radius (m).
        radius: f64,
        /// The circle's centre `[x, y]` (m); none: the robot's start.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        centre: Option<[f64; 2]>,
    },
}

/// The reward rule: the paper's two equations.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind", try_from = "RawRewardRule")]
pub enum RewardRule {
    /// Variable friction: R on success; r_n on a collision step; `push c(t)` on a step that
    /// pushes a box; r_e otherwise.
    StepCost {
        /// R (default: 10).
        success: f64,
        /// r_p, the weight of c(t) on a pushing step (default: -0.5).
        push: f64,
        /// r_e, any other step (default: -1).
        idle: f64,
    },
    /// Variable mass: `R (1 - c(tau))` on success; r_n on a collision step; 0 otherwise.
    EpisodeCost {
        /// R (default: 100).
        success: f64,
    },
}

/// How the starts are laid out at reset.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind", try_from = "RawLayout")]
pub enum Layout {
    /// The starts as given.
    Fixed,
    /// Configurations: the whole scene turned about the robot's start to each heading, each with
    /// boxes 0 and 1 swapped or not (`2 x headings.len()` configurations; `headings.len()` with
    /// `swap: false`); a reset without a configuration draws one uniformly.
    Turned {
        /// Robot headings (rad).
        headings: Vec<f64>,
        /// Whether each heading also comes with boxes 0 and 1 swapped (default, when not given:
        /// true, the paper's; `RawLayout` reads it).
        swap: bool,
    },
    /// A seeded random heading in [-pi, pi) and a random swap at every reset.
    RandomTurn,
    /// A scene drawn from a distribution at every reset: floor, masses, starts and goal
    /// (`task::scenes`).
    Drawn {
        /// The distribution.
        scenes: SceneDistribution,
    },
}

/// The goal part of a distribution.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case", tag = "kind", try_from = "RawGoalDraw")]
pub enum GoalDraw {
    /// A goal region (box 0's centre inside): a rectangle of drawn width and height anywhere in
    /// the room with a place for the box centre.
    Region {
        /// Width and height (m) (default: 0.9 to 2.4; the paper's region is 2.33 x 2.32).
        size: Range,
        /// The least distance from box 0's centre to the region (m) (default: 1.0).
        distance: f64,
    },
    /// Leave a circle of fixed radius (exactly one box centre outside), its centre drawn.
    Circle {
        /// The circle's radius (m) (default: 1.5, the paper's).
        radius: f64,
        /// The x of its centre (m) (default: -1.2 to 1.3: 2.1 m from the walls).
        centre_x: Range,
        /// The y of its centre (m) (default: -0.6 to 0.5).
        centre_y: Range,
        /// The farthest a box centre starts from the circle's centre (m) (default: 1.2).
        reach: f64,
    },
}

/// The distribution of a task's scenes. Every field is validated ([`SceneDistribution::validate`]);
/// the defaults ([`SceneDistribution::friction`], [`SceneDistribution::mass`]) cover what the
/// lab lets a user make.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SceneDistribution {
    /// The mu of each band (default: 0.05 to 1.0 for friction, 0.3 to 0.7 for mass).
    pub mu: Range,
    /// The share of floors with one mu everywhere (default: 0.1 for friction, 1 for mass).
    pub uniform_share: f64,
    /// The share of two-band floors whose band line is vertical (x = const) (default: 0.5).
    pub vertical_share: f64,
    /// How close to a wall the band line may lie (m) (default: 0.8).
    pub line_margin: f64,
    /// Each box's mass (kg) (default: 5 to 20 for friction, 5 to 100 for mass).
    pub mass: Range,
    /// The least gap between a box's footprint and the walls at the start (m) (default: 0.6: the
    /// robot, 0.5 m across, fits between).
    pub wall_clearance: f64,
    /// The least gap between the robot and any box at the start (m) (default: 0.05).
    pub robot_clearance: f64,
    /// The goal.
    pub goal: GoalDraw,
    /// The share of draws whose robot starts behind a box, facing it, on the line from the goal
    /// through it (a robot anywhere else is in the distribution too; this only makes the pushing
    /// itself common early in training) (default: 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub behind_share: f64,
    /// Named scenes of the paper's ([`crate::task::named_scene`]) drawn as members of the
    /// distribution (default: none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub named: Vec<String>,
    /// The share of draws that take one of `named`, picked uniformly, rather than a scene drawn
    /// field by field (default: 0). Training on the paper's layouts beside the drawn ones keeps a
    /// policy sure of the scenes the lab opens with; evaluation over drawn scenes leaves them out
    /// ([`SceneDistribution::without_named`]).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub named_share: f64,
    /// The start noise of a named draw: its robot's and boxes' starts moved by up to this many
    /// metres in x and y and turned by up to this many radians (default: 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub named_noise: f64,
    /// The floor and masses of a named draw (default: drawn).
    #[serde(default, skip_serializing_if = "NamedPhysics::is_drawn")]
    pub named_physics: NamedPhysics,
    /// The share of field-by-field draws redrawn until a detour along the slippery band pays:
    /// the slippery band reaches the goal region and pushing box 0 straight there costs at least
    /// `detour_gain` times the scene's least energy (default: 0; goal regions only). Such scenes
    /// are in the distribution anyway, but rare (4 in 200 at 1.2x), so that a policy trained on
    /// the plain draws hardly meets the scenes where reading the floor pays.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub detour_share: f64,
    /// How much a straight push must cost, over the scene's least energy, for a detour draw
    /// (default: [`DETOUR_GAIN`]).
    #[serde(default = "default_detour_gain", skip_serializing_if = "is_default_detour_gain")]
    pub detour_gain: f64,
}

/// The default [`SceneDistribution::detour_gain`]: a straight push at least 1.4 times the least
/// energy, the scenes where a detour saves at least the paper's 25% or so.
pub const DETOUR_GAIN: f64 = 1.4;

fn default_detour_gain() -> f64 {
    DETOUR_GAIN
}

fn is_default_detour_gain(x: &f64) -> bool {
    *x == DETOUR_GAIN
}

/// The physics of a named scene drawn as a member of a distribution.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum NamedPhysics {
    /// The floor and masses drawn as any scene's are, the layout the named scene's: trained on
    /// the paper's own floor alone, a policy learns where its slippery band lies, not to read it
    /// (measured: with its bands swapped, success at twice the least energy fell from 1.00 to
    /// 0.10; docs/training.md).
    #[default]
    Drawn,
    /// The named scene's own floor and masses.
    Own,
}

impl NamedPhysics {
    /// `drawn` or `own`.
    pub fn name(self) -> &'static str {
        match self {
            NamedPhysics::Drawn => "drawn",
            NamedPhysics::Own => "own",
        }
    }

    /// Parses [`NamedPhysics::name`].
    pub fn parse(name: &str) -> Result<Self, Error> {
        match name {
            "drawn" => Ok(NamedPhysics::Drawn),
            "own" => Ok(NamedPhysics::Own),
            _ => Err(Error::UnknownName { what: "named physics (drawn or own)", name: name.to_string() }),
        }
    }

    fn is_drawn(&self) -> bool {
        *self == NamedPhysics::Drawn
    }
}

/// Everything that defines a task. Every field is validated by [`TaskConfig::validate`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskConfig {
    /// Task name (free text, shown in the UI and policy files).
    pub name: String,
    /// The walled room.
    pub room: Rect,
    /// The friction field.
    pub floor: Floor,
    /// The robot.
    #[serde(default)]
    pub robot: RobotSpec,
    /// Robot start.
    pub robot_start: Pose,
    /// The boxes.
    pub boxes: Vec<BoxSpec>,
    /// Static obstacles.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// Start layout.
    pub layout: Layout,
    /// Success rule.
    pub goal: Goal,
    /// Reward rule.
    pub reward: RewardRule,
    /// Reward of a step in which the robot touches a wall or obstacle (default: -10).
    pub collision_reward: f64,
    /// The episode terminates after more than this many collision steps (default: 100).
    pub max_collisions: u32,
    /// Also count a box touching a wall, obstacle or other box as a collision step (default:
    /// true, as openvrooms did; otherwise a robot could pin a box against a wall, "pushing" at
    /// zero energy and so at zero cost, for ever).
    pub box_contacts_collide: bool,
    /// Actions per episode before truncation (default: 400).
    pub max_steps: u32,
    /// Duration of one action (s) (default: 0.1, 10 Hz).
    pub action_dt: f64,
    /// Physics substeps per action (default: 10; see the README for the convergence test).
    pub substeps: u32,
    /// Uniform start noise: each start is moved by up to this many metres in x and y and turned
    /// by up to this many radians, redrawn (up to 64 times) until nothing overlaps and everything
    /// is inside the room, else the plain starts are used (default: 0, the paper's fixed starts).
    pub start_noise: f64,
    /// Fixed bounds for the fixed-bounds cost variant.
    pub fixed_bounds: FixedBounds,
    /// Weight k of an optional potential-based shaping term `Phi(s') - Phi(s)` added to the reward,
    /// with `Phi = -k x` the distance (m) still to go: box 0 to the goal region, or the farthest box
    /// to the circle's edge. For the undiscounted return this is potential-based shaping, which
    /// leaves the optimal policies unchanged (Ng et al. 1999); under a discount gamma it differs from
    /// `gamma Phi(s') - Phi(s)` by `(1 - gamma) Phi(s')`, a small extra charge on the distance still
    /// to go (0.1 x the distance per step at k = 10, gamma = 0.99), the same for every cost variant
    /// (default: 0, the paper's reward exactly).
    #[serde(default)]
    pub shaping: f64,
    /// Weight k_r of a second potential-based shaping term, `Phi_r = -k_r x` the distance (m) from
    /// the robot to box 0 (a goal region) or, in a circle, to the nearest of the boxes whose
    /// least energy fits the episode's budget (all without one; `task::distance_to_work`): under
    /// a budget that only the lighter box fits, the heavy box nearer the robot does not draw it
    /// away. It tells a robot that starts anywhere where the work is, as
    /// Gymnasium's Pusher rewards the arm's distance to the object (default: 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub approach_shaping: f64,
    /// A step counts as the robot pushing a box (the reward's `push` case) only if the robot
    /// touches the box and the box's footprint travels at least this far (m), measured as the
    /// paper's energy measures it: `|dx| + |dtheta| I(X, Y)/(X Y)`. Otherwise a robot that rests
    /// against a box, or wiggles it by micrometres, "pushes" at E(t) ~ 0 and so at zero cost for ever,
    /// which beats finishing under running bounds (default: 0.005, a tenth of a full-speed step).
    #[serde(default = "default_min_push_travel")]
    pub min_push_travel: f64,
    /// The frame of the observation (default: world, the paper's).
    #[serde(default)]
    pub observation: ObservationFrame,
    /// The energy budget of each episode (default: none): a step that takes the episode's pushing
    /// energy above it ends the episode, unsuccessful (`task::budget`).
    #[serde(default, skip_serializing_if = "BudgetRule::is_none")]
    pub budget: BudgetRule,
    /// Weight w0 of the energy shaping of an episode with a budget B (default: 0): each step is
    /// charged `w (E + Phi' - Phi) / E*`, the energy it spends beyond the least energy still needed
    /// (Phi, [`crate::task::to_go::energy_to_go`]) in units of the scene's least energy E* at the
    /// start, with `w = w0 / (B / E* - 0.9)`, dearer as the budget tightens. Over an episode that
    /// succeeds it sums to `w (E - E*) / E*`, the energy wasted. A step's charge is bounded by the
    /// size of `over_budget_reward` (a scene whose least energy is nearly zero made it unbounded).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub energy_shaping: f64,
    /// The reward of the step that takes the episode over its budget (default: -100).
    #[serde(default = "default_over_budget_reward", skip_serializing_if = "is_default_over_budget_reward")]
    pub over_budget_reward: f64,
}

/// The frame in which the observation gives the poses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ObservationFrame {
    /// World frame, the paper's: `[robot x, y, cos, sin]` then `[x, y, cos, sin]` per box.
    #[default]
    World,
    /// The robot's own frame: `[x, y]` of the start point (the circle's centre) in the robot's
    /// frame and `[cos, sin]` of the robot's heading from its start heading, then per box `[x, y]`
    /// of its centre in the robot's frame and `[cos, sin]` of its angle from the robot's heading.
    /// The same scene turned about the start (the configurations of a turned layout) then gives
    /// the same observations.
    Robot,
    /// The scene as the robot senses it or is told it, for policies of drawn scenes: the robot's
    /// frame, the goal, the floor's bands, each box's mass and the energy budget left
    /// ([`crate::env`] lists every component).
    Scene,
    /// The scene observation and, per box, the direction of steepest descent of its least energy
    /// to go, in the robot's frame: the way to push it that costs least from where it is.
    SceneDescent,
    /// The scene observation with the masses withheld, for a robot that must infer them from how
    /// a box responds: no mass, nothing over a least energy still needed (the masses set it), the
    /// energy spent so far and the last step's instead, boxes in the scene's order (not lightest
    /// first), and the frames of the last few steps ([`crate::env`] lists every component).
    SceneNoMass,
}

impl ObservationFrame {
    /// Every frame.
    pub const ALL: [ObservationFrame; 5] = [
        ObservationFrame::World,
        ObservationFrame::Robot,
        ObservationFrame::Scene,
        ObservationFrame::SceneDescent,
        ObservationFrame::SceneNoMass,
    ];

    /// The name used on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            ObservationFrame::World => "world",
            ObservationFrame::Robot => "robot",
            ObservationFrame::Scene => "scene",
            ObservationFrame::SceneDescent => "scene-descent",
            ObservationFrame::SceneNoMass => "scene-no-mass",
        }
    }

    /// Whether it is a scene observation (the frame of the physics-aware policies).
    pub fn sees_scene(self) -> bool {
        matches!(
            self,
            ObservationFrame::Scene | ObservationFrame::SceneDescent | ObservationFrame::SceneNoMass
        )
    }

    /// Parses a name of [`ObservationFrame::name`].
    pub fn parse(name: &str) -> Result<Self, Error> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == name)
            .ok_or_else(|| Error::UnknownName { what: "observation frame", name: name.to_string() })
    }
}

fn swap_default() -> bool {
    true
}

// The tagged enums above as read ([`crate::math::tagged`]): each one's kind and every variant's
// fields.

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGoal {
    kind: GoalKind,
    region: Option<Rect>,
    radius: Option<f64>,
    centre: Option<[f64; 2]>,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum GoalKind {
    Region,
    LeaveCircle,
}

impl TryFrom<RawGoal> for Goal {
    type Error = String;
    fn try_from(r: RawGoal) -> Result<Self, String> {
        use crate::math::tagged::kind;
        let given =
            [("region", r.region.is_some()), ("radius", r.radius.is_some()), ("centre", r.centre.is_some())];
        Ok(match r.kind {
            GoalKind::Region => {
                let k = kind("region", &given, &["region"])?;
                Goal::Region { region: k.need("region", r.region)? }
            }
            GoalKind::LeaveCircle => {
                let k = kind("leave-circle", &given, &["radius", "centre"])?;
                Goal::LeaveCircle { radius: k.need("radius", r.radius)?, centre: r.centre }
            }
        })
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawRewardRule {
    kind: RewardKind,
    success: Option<f64>,
    push: Option<f64>,
    idle: Option<f64>,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum RewardKind {
    StepCost,
    EpisodeCost,
}

impl TryFrom<RawRewardRule> for RewardRule {
    type Error = String;
    fn try_from(r: RawRewardRule) -> Result<Self, String> {
        use crate::math::tagged::kind;
        let given =
            [("success", r.success.is_some()), ("push", r.push.is_some()), ("idle", r.idle.is_some())];
        Ok(match r.kind {
            RewardKind::StepCost => {
                let k = kind("step-cost", &given, &["success", "push", "idle"])?;
                RewardRule::StepCost {
                    success: k.need("success", r.success)?,
                    push: k.need("push", r.push)?,
                    idle: k.need("idle", r.idle)?,
                }
            }
            RewardKind::EpisodeCost => {
                let k = kind("episode-cost", &given, &["success"])?;
                RewardRule::EpisodeCost { success: k.need("success", r.success)? }
            }
        })
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawLayout {
    kind: LayoutKind,
    headings: Option<Vec<f64>>,
    swap: Option<bool>,
    scenes: Option<SceneDistribution>,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum LayoutKind {
    Fixed,
    Turned,
    RandomTurn,
    Drawn,
}

impl TryFrom<RawLayout> for Layout {
    type Error = String;
    fn try_from(r: RawLayout) -> Result<Self, String> {
        use crate::math::tagged::kind;
        let given =
            [("headings", r.headings.is_some()), ("swap", r.swap.is_some()), ("scenes", r.scenes.is_some())];
        Ok(match r.kind {
            LayoutKind::Fixed => {
                kind("fixed", &given, &[])?;
                Layout::Fixed
            }
            LayoutKind::Turned => {
                let k = kind("turned", &given, &["headings", "swap"])?;
                Layout::Turned {
                    headings: k.need("headings", r.headings)?,
                    swap: r.swap.unwrap_or(swap_default()),
                }
            }
            LayoutKind::RandomTurn => {
                kind("random-turn", &given, &[])?;
                Layout::RandomTurn
            }
            LayoutKind::Drawn => {
                let k = kind("drawn", &given, &["scenes"])?;
                Layout::Drawn { scenes: k.need("scenes", r.scenes)? }
            }
        })
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGoalDraw {
    kind: GoalDrawKind,
    size: Option<Range>,
    distance: Option<f64>,
    radius: Option<f64>,
    centre_x: Option<Range>,
    centre_y: Option<Range>,
    reach: Option<f64>,
}

#[derive(Clone, Copy, Deserialize)]
#[serde(rename_all = "kebab-case")]
enum GoalDrawKind {
    Region,
    Circle,
}

impl TryFrom<RawGoalDraw> for GoalDraw {
    type Error = String;
    fn try_from(r: RawGoalDraw) -> Result<Self, String> {
        use crate::math::tagged::kind;
        let given = [
            ("size", r.size.is_some()),
            ("distance", r.distance.is_some()),
            ("radius", r.radius.is_some()),
            ("centre_x", r.centre_x.is_some()),
            ("centre_y", r.centre_y.is_some()),
            ("reach", r.reach.is_some()),
        ];
        Ok(match r.kind {
            GoalDrawKind::Region => {
                let k = kind("region", &given, &["size", "distance"])?;
                GoalDraw::Region { size: k.need("size", r.size)?, distance: k.need("distance", r.distance)? }
            }
            GoalDrawKind::Circle => {
                let k = kind("circle", &given, &["radius", "centre_x", "centre_y", "reach"])?;
                GoalDraw::Circle {
                    radius: k.need("radius", r.radius)?,
                    centre_x: k.need("centre_x", r.centre_x)?,
                    centre_y: k.need("centre_y", r.centre_y)?,
                    reach: k.need("reach", r.reach)?,
                }
            }
        })
    }
}

fn default_min_push_travel() -> f64 {
    0.005
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn default_over_budget_reward() -> f64 {
    -100.0
}

fn is_default_over_budget_reward(x: &f64) -> bool {
    *x == default_over_budget_reward()
}

/// The version of the tasks: policy files record it, and a policy of a version whose physics
/// differ is refused. 2: drawn scenes, vertical band lines, the scene observation and energy
/// budgets as a condition (0.3.0; the physics of version 1 is unchanged, so its files load);
/// 1: box-floor friction inside the contact solve (0.2.0); 0: friction applied after the solve
/// (0.1.x).
pub const TASK_VERSION: u32 = 2;

/// The oldest task version whose physics this build runs unchanged.
pub const OLDEST_SAME_PHYSICS: u32 = 1;

/// Start noise of training and evaluation in the task's own scenes (m and rad). With a fixed
/// start and a greedy policy all 30 evaluation episodes would be one episode; a policy trained
/// without noise reached only 0.63 to 0.87 greedy success on noisy starts (docs/training.md).
pub const START_NOISE: f64 = 0.05;

/// The room of OpenRooms scene0420_01.
pub const ROOM: Rect = Rect { x_min: -3.418, x_max: 3.533, y_min: -2.803, y_max: 2.722 };

impl TaskConfig {
    /// Variable friction pushing, the paper's first task, with the values of its code
    /// (openvrooms: the task yaml and `relocate_env.py`): room, bands, box, starts, goal, reward,
    /// collisions and 400 steps of 0.1 s.
    pub fn friction() -> Self {
        Self {
            name: "friction".into(),
            room: ROOM,
            floor: Floor::two_band(),
            robot: RobotSpec::default(),
            robot_start: Pose { x: -1.8, y: -0.4, angle: 0.0 },
            boxes: vec![BoxSpec {
                mass: 10.0,
                size_x: 0.4529,
                size_y: 0.4529,
                start: Pose { x: -1.2, y: -0.4, angle: 0.0 },
            }],
            obstacles: vec![],
            layout: Layout::Fixed,
            goal: Goal::Region {
                region: Rect { x_min: 1.2, x_max: ROOM.x_max, y_min: 0.4, y_max: ROOM.y_max },
            },
            reward: RewardRule::StepCost { success: 10.0, push: -0.5, idle: -1.0 },
            collision_reward: -10.0,
            max_collisions: 100,
            box_contacts_collide: true,
            max_steps: 400,
            action_dt: 0.1,
            substeps: 10,
            start_noise: 0.0,
            fixed_bounds: FixedBounds::default(),
            shaping: 0.0,
            approach_shaping: 0.0,
            energy_shaping: 0.0,
            min_push_travel: default_min_push_travel(),
            observation: ObservationFrame::World,
            budget: BudgetRule::None,
            over_budget_reward: default_over_budget_reward(),
        }
    }

    /// Variable mass pushing, the paper's second task, with the values of openvrooms: two boxes of
    /// 10 and 50 kg, the layout turned to 4 robot headings with the boxes swapped or not (8
    /// configurations).
    pub fn mass() -> Self {
        let b =
            |mass, y| BoxSpec { mass, size_x: 0.453, size_y: 0.967, start: Pose { x: 0.7, y, angle: 0.0 } };
        Self {
            name: "mass".into(),
            floor: Floor::uniform(0.5),
            robot_start: Pose::default(),
            boxes: vec![b(10.0, 0.7), b(50.0, -0.7)],
            layout: Layout::Turned {
                headings: vec![
                    0.0,
                    -core::f64::consts::PI,
                    -core::f64::consts::FRAC_PI_2,
                    core::f64::consts::FRAC_PI_2,
                ],
                swap: true,
            },
            goal: Goal::LeaveCircle { radius: 1.5, centre: None },
            reward: RewardRule::EpisodeCost { success: 100.0 },
            ..Self::friction()
        }
    }

    /// The scenario beside the paper's mass task in which the physical cost decides (measured in
    /// docs/results.md): the 50 kg box 0.9 m straight ahead of the robot, the 10 kg one 0.9 m to
    /// its left, the scene turned to the four headings with the boxes never swapped. A scripted
    /// push takes the heavy box out in 22 steps and 153 J, the light one in 34 steps and 32 J: a
    /// robot that counts only time takes the heavy box, one that counts joules turns to the light.
    pub fn mass_near() -> Self {
        let mut cfg = Self::mass();
        cfg.name = "mass-near".into();
        let radial = |x: f64, y: f64| Pose { x, y, angle: y.atan2(x) };
        cfg.boxes[0].start = radial(0.0, 0.9);
        cfg.boxes[1].start = radial(0.9, 0.0);
        if let Layout::Turned { swap, .. } = &mut cfg.layout {
            *swap = false;
        }
        cfg
    }

    /// The names [`TaskConfig::named`] knows.
    pub const NAMES: [&'static str; 3] = ["friction", "mass", "mass-near"];

    /// The centre of a leave-circle goal: its own, or the robot's start.
    pub fn circle_centre(&self) -> DVec2 {
        match self.goal {
            Goal::LeaveCircle { centre: Some([x, y]), .. } => DVec2::new(x, y),
            _ => self.robot_start.pos(),
        }
    }

    /// Whether this task pays its cost once per episode (the mass tasks) rather than per step.
    pub fn is_episode_cost(&self) -> bool {
        matches!(self.reward, RewardRule::EpisodeCost { .. })
    }

    /// A task by name: `friction`, `mass` or `mass-near`.
    pub fn named(name: &str) -> Result<Self, Error> {
        match name {
            "friction" => Ok(Self::friction()),
            "mass" => Ok(Self::mass()),
            "mass-near" => Ok(Self::mass_near()),
            _ => Err(Error::UnknownName { what: "task", name: name.to_string() }),
        }
    }

    /// Parses and validates a JSON config.
    pub fn from_json(text: &str) -> Result<Self, Error> {
        if text.len() > MAX_CONFIG_BYTES {
            return Err(Error::Parse {
                what: "task config",
                message: format!("{} bytes, above the limit of {MAX_CONFIG_BYTES}", text.len()),
            });
        }
        let cfg: TaskConfig = serde_json::from_str(text)
            .map_err(|e| Error::Parse { what: "task config", message: e.to_string() })?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Checks every field, naming the first one at fault.
    pub fn validate(&self) -> Result<(), Error> {
        self.validate_room_and_floor()?;
        self.robot.validate()?;
        self.validate_bodies()?;
        self.validate_layout()?;
        self.validate_goal_and_reward()?;
        self.validate_timing_and_cost()?;
        // Every start configuration must fit: inside the room, nothing overlapping.
        let n = self.configuration_count().max(1);
        for i in 0..n {
            let (robot, boxes) = match self.layout {
                Layout::RandomTurn | Layout::Drawn { .. } => {
                    (self.robot_start, self.boxes.iter().map(|b| b.start).collect())
                }
                _ => self.configuration(i)?,
            };
            self.check_starts(&robot, &boxes, 0.0)?;
        }
        Ok(())
    }

    fn validate_room_and_floor(&self) -> Result<(), Error> {
        let r = &self.room;
        for (f, x) in [
            ("room.x_min", r.x_min),
            ("room.x_max", r.x_max),
            ("room.y_min", r.y_min),
            ("room.y_max", r.y_max),
        ] {
            check_range(f, x, -50.0, 50.0)?;
        }
        if r.x_max - r.x_min < 1.0 || r.y_max - r.y_min < 1.0 {
            return Err(Error::invalid("room", "must be at least 1 m by 1 m"));
        }
        check_range("floor.mu_below", self.floor.mu_below, MU_LIMITS.min, MU_LIMITS.max)?;
        check_range("floor.mu_above", self.floor.mu_above, MU_LIMITS.min, MU_LIMITS.max)?;
        check_range("floor.split_y", self.floor.split_y, -100.0, 100.0)?;
        if let Some(x) = self.floor.split_x {
            check_range("floor.split_x", x, -100.0, 100.0)?;
        }
        Ok(())
    }

    fn validate_bodies(&self) -> Result<(), Error> {
        if self.boxes.is_empty() || self.boxes.len() > MAX_BOXES {
            return Err(Error::invalid(
                "boxes",
                format!("must hold 1 to {MAX_BOXES} boxes, not {}", self.boxes.len()),
            ));
        }
        for (i, b) in self.boxes.iter().enumerate() {
            check_range(&format!("boxes[{i}].mass"), b.mass, MASS_LIMITS.min, MASS_LIMITS.max)?;
            check_range(&format!("boxes[{i}].size_x"), b.size_x, 0.05, 3.0)?;
            check_range(&format!("boxes[{i}].size_y"), b.size_y, 0.05, 3.0)?;
            check_pose(&format!("boxes[{i}].start"), &b.start)?;
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            check_range(&format!("obstacles[{i}].size_x"), o.size_x, 0.01, 20.0)?;
            check_range(&format!("obstacles[{i}].size_y"), o.size_y, 0.01, 20.0)?;
            check_pose(&format!("obstacles[{i}].pose"), &o.pose)?;
        }
        if self.obstacles.len() > MAX_OBSTACLES {
            return Err(Error::invalid("obstacles", format!("at most {MAX_OBSTACLES}")));
        }
        check_pose("robot_start", &self.robot_start)
    }

    fn validate_layout(&self) -> Result<(), Error> {
        if let Layout::Drawn { scenes } = &self.layout {
            scenes.validate(self)?;
        }
        if let Layout::Turned { headings, .. } = &self.layout {
            if headings.is_empty() || headings.len() > 64 {
                return Err(Error::invalid("layout.headings", "must hold 1 to 64 headings"));
            }
            for (i, h) in headings.iter().enumerate() {
                check_range(&format!("layout.headings[{i}]"), *h, -10.0, 10.0)?;
            }
        }
        Ok(())
    }

    fn validate_goal_and_reward(&self) -> Result<(), Error> {
        match self.goal {
            Goal::Region { region } => {
                for (f, x) in [
                    ("goal.region.x_min", region.x_min),
                    ("goal.region.x_max", region.x_max),
                    ("goal.region.y_min", region.y_min),
                    ("goal.region.y_max", region.y_max),
                ] {
                    check_range(f, x, -100.0, 100.0)?;
                }
                if region.x_min >= region.x_max || region.y_min >= region.y_max {
                    return Err(Error::invalid("goal.region", "must have x_min < x_max and y_min < y_max"));
                }
            }
            Goal::LeaveCircle { radius, centre } => {
                check_range("goal.radius", radius, 0.1, 50.0)?;
                if let Some([x, y]) = centre {
                    check_range("goal.centre[0]", x, self.room.x_min, self.room.x_max)?;
                    check_range("goal.centre[1]", y, self.room.y_min, self.room.y_max)?;
                }
            }
        }
        match self.reward {
            RewardRule::StepCost { success, push, idle } => {
                check_range("reward.success", success, -1e6, 1e6)?;
                check_range("reward.push", push, -1e6, 1e6)?;
                check_range("reward.idle", idle, -1e6, 1e6)?;
            }
            RewardRule::EpisodeCost { success } => check_range("reward.success", success, -1e6, 1e6)?,
        }
        check_range("collision_reward", self.collision_reward, -1e6, 1e6)
    }

    fn validate_timing_and_cost(&self) -> Result<(), Error> {
        if self.max_steps == 0 || self.max_steps > 100_000 {
            return Err(Error::invalid("max_steps", "must be 1 to 100000"));
        }
        check_range("action_dt", self.action_dt, 0.01, 1.0)?;
        if self.substeps == 0 || self.substeps > 1000 {
            return Err(Error::invalid("substeps", "must be 1 to 1000"));
        }
        let dt = self.action_dt / self.substeps as f64;
        if !(1e-4..=0.05).contains(&dt) {
            return Err(Error::invalid(
                "substeps",
                format!("give a physics step of {dt} s; it must be within 1e-4 to 0.05 s"),
            ));
        }
        check_range("start_noise", self.start_noise, 0.0, 1.0)?;
        check_range("shaping", self.shaping, 0.0, 100.0)?;
        check_range("approach_shaping", self.approach_shaping, 0.0, 100.0)?;
        check_range("energy_shaping", self.energy_shaping, 0.0, 1000.0)?;
        check_range("min_push_travel", self.min_push_travel, 0.0, 1.0)?;
        check_range("fixed_bounds.step", self.fixed_bounds.step, 1e-9, 1e9)?;
        check_range("fixed_bounds.episode", self.fixed_bounds.episode, 1e-9, 1e12)?;
        self.budget.validate()?;
        check_range("over_budget_reward", self.over_budget_reward, -1e6, 1e6)
    }

    /// Physics substep (s).
    pub fn dt(&self) -> f64 {
        self.action_dt / self.substeps as f64
    }

    /// The world this task is made of, apart from its starts.
    pub fn scene(&self) -> Scene {
        Scene {
            room: self.room,
            floor: self.floor,
            robot: self.robot,
            boxes: self.boxes.iter().map(BoxSpec::shape).collect(),
            obstacles: self.obstacles.clone(),
            dt: self.dt(),
        }
    }
}

impl BoxSpec {
    /// The box's body (mass and footprint), without its start.
    pub fn shape(&self) -> BoxShape {
        BoxShape { mass: self.mass, size_x: self.size_x, size_y: self.size_y }
    }
}

/// The mu a floor band may have (a task's scenes draw from a narrower range: its distribution).
pub const MU_LIMITS: Range = Range::new(0.0, 10.0);
/// The mass a box may have (kg).
pub const MASS_LIMITS: Range = Range::new(0.1, 1000.0);

/// Largest accepted config document (bytes).
pub const MAX_CONFIG_BYTES: usize = 1 << 20;
/// Most obstacles in a task.
pub const MAX_OBSTACLES: usize = 64;

fn check_pose(field: &str, p: &Pose) -> Result<(), Error> {
    check_range(&format!("{field}.x"), p.x, -100.0, 100.0)?;
    check_range(&format!("{field}.y"), p.y, -100.0, 100.0)?;
    check_range(&format!("{field}.angle"), p.angle, -100.0, 100.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_round_trip_through_json() {
        for cfg in [TaskConfig::friction(), TaskConfig::mass()] {
            cfg.validate().unwrap();
            let json = serde_json::to_string(&cfg).unwrap();
            assert_eq!(TaskConfig::from_json(&json).unwrap(), cfg);
        }
        assert_eq!(TaskConfig::mass().configuration_count(), 8);
        // A config written before `min_push_travel` existed loads with its default.
        let mut old: serde_json::Value = serde_json::to_value(TaskConfig::friction()).unwrap();
        old.as_object_mut().unwrap().remove("min_push_travel");
        assert_eq!(TaskConfig::from_json(&old.to_string()).unwrap().min_push_travel, 0.005);
        assert!(matches!(TaskConfig::named("stairs"), Err(Error::UnknownName { .. })));
    }

    #[test]
    fn bad_fields_are_named() {
        type Mutation = Box<dyn Fn(&mut TaskConfig)>;
        let cases: Vec<(Mutation, &str)> = vec![
            (Box::new(|c| c.boxes[0].mass = -10.0), "boxes[0].mass"),
            (Box::new(|c| c.boxes[0].mass = f64::NAN), "boxes[0].mass"),
            (Box::new(|c| c.floor.mu_above = 11.0), "floor.mu_above"),
            (Box::new(|c| c.floor.mu_below = -0.1), "floor.mu_below"),
            (Box::new(|c| c.boxes[0].size_x = 0.0), "boxes[0].size_x"),
            (Box::new(|c| c.boxes[0].size_y = 40.0), "boxes[0].size_y"),
            (Box::new(|c| c.robot_start.x = 9.0), "robot_start"),
            (Box::new(|c| c.boxes[0].start.x = -1.7), "boxes[0].start"),
            (Box::new(|c| c.boxes[0].start.x = 3.4), "boxes[0].start"),
            (Box::new(|c| c.boxes.clear()), "boxes"),
            (Box::new(|c| c.substeps = 0), "substeps"),
            (Box::new(|c| c.robot.mass = f64::INFINITY), "robot.mass"),
            (Box::new(|c| c.max_steps = 0), "max_steps"),
            (Box::new(|c| c.min_push_travel = f64::NAN), "min_push_travel"),
            (Box::new(|c| c.min_push_travel = -0.001), "min_push_travel"),
        ];
        for (mutate, field) in cases {
            let mut cfg = TaskConfig::friction();
            mutate(&mut cfg);
            match cfg.validate() {
                Err(Error::InvalidConfig { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
        let mut cfg = TaskConfig::mass();
        cfg.boxes[1].start = Pose { x: 0.7, y: 0.2, angle: 0.0 };
        assert!(
            matches!(cfg.validate(), Err(Error::InvalidConfig { field, .. }) if field == "boxes[1].start")
        );
    }
}
