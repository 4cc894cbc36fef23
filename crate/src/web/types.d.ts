
/** A cost variant: none, or the energy and bounds of the paper's c(t) and c(tau). */
export type CostVariant = "none" | "pushing-running" | "pushing-fixed" | "robot-running" | "exact-running";
/** An energy: the paper's pushing energy E(t), the exact friction work, or the robot's wheel work. */
export type EnergyKind = "pushing" | "exact" | "robot";
/** The robot's drive: Fetch's torque- and power-limited wheels, or an ideal velocity servo. */
export type Drive = "fetch" | "servo";
/** The frame of the observation. */
/** "scene": the physics a robot could sense or be told (the floor, the masses, the goal, the
 * budget), in the robot's frame; `env.observationNames()` names each component. */
export type ObservationFrame = "world" | "robot" | "scene" | "scene-descent" | "scene-no-mass";
/** The tasks `new Env(task)` and recipes name. */
export type TaskName = "friction" | "mass" | "mass-near";
/** Which case of the paper's reward a step fell into. */
export type RewardCase = "success" | "collision" | "over-budget" | "push" | "idle";

/** The options of `new Env(task, options)` and `Env.fromPolicy(policy, options)`; every one optional. */
export interface EnvOptions {
  cost?: CostVariant;
  /** A whole task config (as `env.config()` gives it), in place of the named task's. */
  config?: TaskConfig;
  muBelow?: number;
  muAbove?: number;
  /** Box masses (kg), in config order. */
  masses?: number[];
  /** Start noise (m and rad). */
  startNoise?: number;
  drive?: Drive;
  observation?: ObservationFrame;
}

/** Every term of a step, by name (energies in J). */
export interface StepInfo {
  step: number;
  pushingEnergy: number;
  exactWork: number;
  robotEnergy: number;
  stepCost: number;
  /** c(tau), on the step that ends a successful episode of the mass task; else null. */
  episodeCost: number | null;
  pushing: boolean;
  collision: boolean;
  collisions: number;
  success: boolean;
  case: RewardCase;
  shaping: number;
  /** The step spent more than the episode's energy budget (and ended it). */
  overBudget: boolean;
}

/** What `env.step(action)` returns: Gymnasium's tuple with Safety-Gymnasium's cost. */
export interface StepResult {
  reward: number;
  cost: number;
  terminated: boolean;
  truncated: boolean;
  info: StepInfo;
}

/** The summary of an episode so far (energies in J; alpha null while the box has not moved). */
export interface EpisodeSummary {
  configuration: number;
  steps: number;
  episodeReturn: number;
  success: boolean;
  collidedOut: boolean;
  collisions: number;
  pushingEnergy: number;
  exactWork: number;
  robotEnergy: number;
  alpha: number | null;
  /** Box 0's path on the rougher band (m); null on a floor of one mu. */
  roughPath: number | null;
  /** The scene's least pushing energy at the start (J). */
  leastEnergy: number | null;
  /** The episode's energy budget (J), or null. */
  budget: number | null;
  /** Did it end by spending more than its budget? */
  overBudget: boolean;
  pushedOut: number | null;
  heavyChosen: boolean | null;
  episodeCost: number | null;
}

/** What `env.episode()` returns. */
export interface Episode {
  summary: EpisodeSummary;
  robotPath: [number, number][];
  boxPaths: [number, number][][];
  /** The least pushing energy still needed to reach the goal (J). */
  energyToGo: number;
}

export interface Pose { x: number; y: number; angle?: number; }
export interface Rect { xMin: number; xMax: number; yMin: number; yMax: number; }
/** The friction field: `muBelow` below the band line y = `splitY`, `muAbove` above; with `splitX` the line is x = `splitX` (`muBelow` left of it). */
export interface Floor { muBelow: number; muAbove: number; splitY?: number; splitX?: number | null; }
export interface RobotSpec {
  radius: number; mass: number; wheelRadius: number; track: number; wheelLimit: number;
  speedFraction: number; maxTorque: number; maxPower: number; drive?: Drive;
}
export interface BoxSpec { mass: number; sizeX: number; sizeY: number; start: Pose; }
export interface Obstacle { pose: Pose; sizeX: number; sizeY: number; }
/** Where episodes start: as given; the scene turned to each heading (each with the boxes swapped or
 *  not, unless `swap` is false); or a seeded random turn and swap at every reset. */
/** A range of a drawn quantity. */
export interface Range { min: number; max: number; }

/** The distribution of a task's scenes (a physics-aware policy's `layout: { kind: "drawn" }`). */
export interface SceneDistribution {
  mu: Range; uniformShare: number; verticalShare: number; lineMargin: number; mass: Range;
  wallClearance: number; robotClearance: number;
  goal: { kind: "region"; size: Range; distance: number }
    | { kind: "circle"; radius: number; centreX: Range; centreY: Range; reach: number };
  behindShare?: number;
  /** Named scenes of the paper's drawn as members, in `namedShare` of draws, their starts jittered by `namedNoise`. */
  named?: string[]; namedShare?: number; namedNoise?: number; namedPhysics?: NamedPhysics;
  /** The share of draws redrawn until a detour along the slippery band pays `detourGain` times
   * the least energy (goal regions; default 0 and 1.4). */
  detourShare?: number; detourGain?: number;
}

/** The energy budget of each episode: none, at most some joules, a factor of the scene's least
 *  energy, or drawn per episode (none in `noneShare` of episodes, else a factor from the range). */
export type BudgetRule = { kind: "none" } | { kind: "joules"; joules: number } | { kind: "factor"; factor: number }
  | { kind: "drawn"; noneShare: number; factor: Range };

/** The floor and masses of a named scene drawn as a member: drawn, or the scene's own. */
export type NamedPhysics = "drawn" | "own";

export type Layout = { kind: "fixed" } | { kind: "turned"; headings: number[]; swap?: boolean } | { kind: "random-turn" }
  | { kind: "drawn"; scenes: SceneDistribution };
/** Success: the box centre inside a region, or exactly one box out of a circle (about the robot's start unless `centre` is given). */
export type Goal = { kind: "region"; region: Rect } | { kind: "leave-circle"; radius: number; centre?: [number, number] };
export type RewardRule =
  | { kind: "step-cost"; success: number; push: number; idle: number }
  | { kind: "episode-cost"; success: number };
export interface FixedBounds { step: number; episode: number; }

/** A task, as `env.config()` gives it and `{ config }` takes it. */
export interface TaskConfig {
  name: string;
  room: Rect;
  floor: Floor;
  robot?: RobotSpec;
  robotStart: Pose;
  boxes: BoxSpec[];
  obstacles?: Obstacle[];
  layout: Layout;
  goal: Goal;
  reward: RewardRule;
  collisionReward: number;
  maxCollisions: number;
  boxContactsCollide: boolean;
  maxSteps: number;
  actionDt: number;
  substeps: number;
  startNoise: number;
  fixedBounds: FixedBounds;
  shaping?: number;
  /** Weight of the approach shaping (the robot's distance to the box it must push). */
  approachShaping?: number;
  minPushTravel?: number;
  observation?: ObservationFrame;
  /** Each episode's energy budget (a physics-aware policy's training draws one per episode). */
  budget?: BudgetRule;
  /** Weight of the energy shaping of episodes with a budget. */
  energyShaping?: number;
  /** The reward of the step that takes the episode over its budget (default -100). */
  overBudgetReward?: number;
}

export interface RunningBounds { min: number; max: number; count: number; }
/** The bounds that turn energies into the costs c(t) and c(tau). */
export interface Normaliser { variant: CostVariant; step: RunningBounds; episode: RunningBounds; fixed: FixedBounds; }

/** Where `env.place(starts)` puts the robot and the boxes (either optional). */
export interface Starts { robot?: Pose; boxes?: Pose[]; }

/** An energy budget and the PID controller of its Lagrange multiplier. */
export interface Budget {
  joules: number;
  energy?: EnergyKind;
  kp?: number;
  ki?: number;
  kd?: number;
  dDelay?: number;
  pEma?: number;
  dEma?: number;
  maxMultiplier?: number;
  startJoules?: number | null;
  annealFraction?: number;
  shapeCost?: boolean;
  /** Discount of the cost critic (default: the reward's gamma). */
  costGamma?: number | null;
}

/** PPO hyperparameters that override the preset's (null or absent: the preset's). In the page
 *  `numEnvs x numSteps` is at most 65,536 and an update's estimated work is bounded (see `Trainer`). */
export interface PpoOverrides {
  learningRate?: number | null; numEnvs?: number | null; numSteps?: number | null; minibatchSize?: number | null;
  updateEpochs?: number | null; entCoef?: number | null; gamma?: number | null; gaeLambda?: number | null;
  clipCoef?: number | null; hidden?: number[] | null; annealLr?: boolean | null;
}

/** A training recipe (`new Trainer(recipe)`); every field optional, defaults as `pushwork train`. */
export interface Recipe {
  task?: TaskName;
  cost?: CostVariant;
  seed?: number;
  steps?: number;
  preset?: "default" | "paper";
  configuration?: number | null;
  startNoise?: number;
  shaping?: number | null;
  observation?: ObservationFrame | null;
  drive?: Drive | null;
  ppo?: PpoOverrides;
  /** A budget object, or a number of joules. */
  budget?: Budget | number | null;
  /** Drawn scenes (the task's distribution) in place of its own starts. */
  drawnScenes?: boolean;
  /** Each episode's energy budget as the policy sees it (with the scene observation) and a hard limit. */
  budgetRule?: BudgetRule;
  overBudgetReward?: number | null;
  approachShaping?: number;
  behindShare?: number;
  /** With drawn scenes (friction), the share redrawn until a detour along the slippery band pays
   * `detourGain` times the least energy (default 0 and 1.4). */
  detourShare?: number;
  detourGain?: number;
  /** With drawn scenes, the share that are the task's own scenes of the paper, their start noise, their physics. */
  namedShare?: number;
  namedNoise?: number;
  namedPhysics?: NamedPhysics;
  budgetAfter?: number;
  energyShaping?: number;
  /** Train on this scene (a task config of the task) in place of the task's own starts. */
  scene?: TaskConfig | null;
  /** The policy a fine-tuning (`Trainer.fineTune`) started from, by name. */
  from?: string | null;
}

/** The statistics of one PPO update. */
export interface UpdateStats {
  update: number; globalStep: number; learningRate: number; pgLoss: number; vLoss: number;
  entropy: number; approxKl: number; clipfrac: number; explainedVariance: number | null;
  klCoef: number; epochs: number; episodes: number; meanReturn: number | null;
  successRate: number | null; successEnergy: number | null; successExactWork: number | null;
  lagrangeMultiplier: number; episodeEnergy: number | null; costVLoss: number;
}

/** What `trainer.run(updates)` returns; `totalSteps`: the steps when done (whole updates, so at
 * least the recipe's `steps`). */
export interface Progress {
  steps: number; totalSteps: number; updates: number; done: boolean;
  /** Episodes that ended in the updates of this call, their success rate and mean energy of successes. */
  episodes: number; successRate: number | null; successEnergy: number | null;
  lagrangeMultiplier: number; episodeEnergy: number | null;
  last: UpdateStats;
}

/** The options of `evaluatePolicy(policy, options)`. */
export interface EvalOptions {
  /** 1 to 1000 (default 30). */
  episodes?: number;
  seed?: number;
  startNoise?: number;
  /** Report the share of episodes within this budget (J; default: a budget policy's own). */
  budget?: number;
  budgetEnergy?: EnergyKind;
  trajectories?: boolean;
  /** Run every episode in this start configuration (default: episode i runs configuration i mod count). */
  configuration?: number;
  /** Physics edits, as `new Env`'s options. */
  env?: EnvOptions;
  /** "task" (default: the policy's own), "random" (drawn from the task's distribution: episode i
   * with `sceneSeed + i`), or a paper's scene by name ("friction", "mass-0" to "mass-7",
   * "mass-near-0" to "mass-near-3"). */
  scenes?: string;
  /** The seed of the first drawn scene (default 0). */
  sceneSeed?: number;
  /** The budget each episode is given and its policy sees: "none" (default), "90J", "1.3x" of
   * the scene's least energy. */
  budgetRule?: string;
  /** Time a scripted push of each box too (mass tasks), for `quickerRate` (default false). */
  scripted?: boolean;
  /** Draw each action from the policy's distribution instead of the most probable one (default
   * false: greedy), seeded by the episode's seed. */
  sampled?: boolean;
  /** With `scenes: "random"` in the friction task: only scenes where a detour along the slippery
   * band pays, a straight push costing at least this many times the least energy (1 to 10). */
  detourGain?: number;
}

export interface ConfigurationCounts { configuration: number; episodes: number; successes: number; heavy: number; }
export interface EvalEpisode {
  summary: EpisodeSummary; robotPath: [number, number][]; boxPaths: [number, number][][];
  /** The scene the episode played (drawn or named scenes). */
  scene?: TaskConfig;
  /** Each box's least energy at the start (J), each box's mass (kg). */
  boxLeast: number[]; masses: number[];
  /** The energy of pushing box 0 straight to the goal (J), and whether the slippery band reaches it. */
  straightEnergy: number | null; slipperyReachesGoal: boolean;
  /** Steps of a scripted push of each box (null: it did not get out), with `scripted`. */
  scriptedSteps: (number | null)[];
  /** The action of every step, by index (with `trajectories`). */
  actions: number[];
}

/** What `evaluatePolicy` returns (means over no episode are null). */
export interface EvalReport {
  task: string; episodes: number; successRate: number;
  meanEnergy: number | null; meanExactWork: number | null; meanRobotEnergy: number | null;
  meanReturn: number; alpha: (number | null)[]; medianAlpha: number | null; heavyRate: number | null;
  configurations: ConfigurationCounts[]; meanSteps: number; meanEnergyAll: number;
  energyP90: number | null; budget: number | null; budgetEnergy: EnergyKind | null;
  withinBudget: number | null; runs: EvalEpisode[];
  /** Box 0's mean path on the rougher band (m), the scenes' mean least energy (J), the successes'
   * energy over it, the share ended over budget, the share of successes that took the lightest and
   * (with `scripted`) the quicker box. */
  meanRoughPath: number | null; meanLeastEnergy: number | null; meanEnergyRatio: number | null;
  overBudgetRate: number | null; lighterRate: number | null; quickerRate: number | null;
}

export interface TaskInfo {
  name: string; boxes: number; configurations: number; observationSize: number; trainingShaping: number;
  /** The size of the scene observation (`observation: "scene"`). */
  sceneObservationSize: number;
  /** The distribution of the task's scenes (what a physics-aware policy was trained on). */
  scenes: unknown;
}

/** The engine's constants (`constants()`), so that JS copies none. */
export interface Constants {
  version: string; tasks: TaskInfo[]; costVariants: CostVariant[]; energyKinds: EnergyKind[];
  drives: Drive[]; observationFrames: ObservationFrame[]; actions: string[]; stopAction: number;
  startNoise: number;
  /** What `TaskConfig` validation accepts for the physics edits: mu of a band, a box's mass (kg),
   * and the most boxes a scene may hold. */
  editRanges: { mu: { min: number; max: number }; mass: { min: number; max: number }; boxes: number };
  maxPolicyBytes: number; maxConfigBytes: number; maxCheckpointBytes: number;
  maxEvalEpisodes: number;
  /** Most physics substeps one `evaluatePolicy` may run (episodes x maxSteps x substeps). */
  maxEvalSubsteps: number;
  maxUpdatesPerRun: number; maxTrainSteps: number;
  /** Most samples (`numEnvs x numSteps`) one update of a page's trainer may collect. */
  maxPageBatch: number;
  /** Most estimated multiply-adds of one update's epochs in the page. */
  maxUpdateWork: number;
  maxStepsPerCall: number;
  /** The largest seed, 2^53 - 1. */
  maxSeed: number;
}

/** The options of `renderer.draw(env, options)`. */
export interface RenderOptions {
  /** Draw the robot's and the boxes' paths (default true). */
  paths?: boolean;
  /** Label the bands, the boxes' masses and the goal (default true). */
  labels?: boolean;
  /** A legend under the floor (default true): the bands with their mu, the box paths, the robot
   * path, the goal, the faint paths; `renderer.legend(env)` gives the same entries to a page. */
  legend?: boolean;
  /** A caption in the top corner (at most 200 characters). */
  title?: string;
  /** The colour of the robot's outline (a CSS colour; at most 64 characters). */
  accent?: string;
  /** The part of the floor to draw (m); default: the whole room. */
  view?: Rect;
}
