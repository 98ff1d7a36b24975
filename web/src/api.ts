// The REST API of endoswarm serve (docs/api.md): typed fetch helpers and
// problem+json errors.

export interface FieldProblem {
  path: string;
  message: string;
}

/** An HTTP error answered as RFC 9457 problem+json. */
export class ProblemError extends Error {
  constructor(
    readonly status: number,
    readonly title: string,
    readonly detail: string,
    readonly errors: FieldProblem[],
  ) {
    super(detail || title || `HTTP ${status}`);
  }
}

export interface ScenarioSummary {
  name: string;
  description?: string;
}

export interface Progress {
  runs_total: number;
  runs_done: number;
  runs_queued: number;
  runs_running: number;
  runs_succeeded: number;
  runs_failed: number;
  runs_cancelled: number;
  fraction: number;
  eta_s: number | null;
}

export interface BoxStats {
  n: number;
  min: number;
  q1: number;
  median: number;
  q3: number;
  max: number;
  outliers: number[];
}

export interface Statistic {
  robots: number;
  t_s: number;
  collected: BoxStats;
  collected_per_robot: BoxStats;
}

export interface ExperimentConfig {
  name?: string;
  scenario: string;
  robot_counts: number[];
  runs_per_count: number;
  duration_s: number;
  checkpoints_s: number[];
  seed?: number;
  trace_interval_s?: number;
  speed?: number;
  params?: Record<string, unknown>;
}

export interface Experiment {
  id: number;
  name: string | null;
  status: string;
  config: ExperimentConfig;
  created_at: string;
  started_at: string | null;
  finished_at: string | null;
  progress: Progress;
  statistics?: Statistic[];
}

export interface RunSummary {
  id: number;
  experiment_id: number;
  status: string;
  progress: number;
  robots: number;
  repetition: number;
  seed: number;
  error: string | null;
}

export interface RunDetail extends RunSummary {
  checkpoints: { t_s: number; collected: number; per_robot: number[] }[];
  gland_names: string[];
}

export interface Trace {
  run_id: number;
  gland_names: string[];
  columns: string[];
  rows: (number | string | boolean | null)[][];
}

/** The bearer token for mutating requests, when the server needs one. */
export function token(): string {
  return localStorage.getItem("endoswarm.token") ?? "";
}

export function setToken(value: string): void {
  localStorage.setItem("endoswarm.token", value);
}

async function request<T>(method: string, path: string, body?: unknown): Promise<T> {
  const headers: Record<string, string> = { Accept: "application/json" };
  if (body !== undefined) headers["Content-Type"] = "application/json";
  if (method !== "GET" && token()) headers["Authorization"] = `Bearer ${token()}`;
  const response = await fetch(path, {
    method,
    headers,
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  const text = await response.text();
  const parsed = text ? safeParse(text) : null;
  if (!response.ok) {
    const problem = (parsed ?? {}) as {
      title?: string;
      detail?: string;
      errors?: FieldProblem[];
    };
    throw new ProblemError(
      response.status,
      problem.title ?? response.statusText,
      problem.detail ?? "",
      problem.errors ?? [],
    );
  }
  return parsed as T;
}

function safeParse(text: string): unknown {
  try {
    return JSON.parse(text);
  } catch {
    return { detail: text };
  }
}

export const api = {
  scenarios: () => request<{ scenarios: ScenarioSummary[] }>("GET", "api/scenarios"),
  experiments: (limit = 50) =>
    request<{ experiments: Experiment[]; next_cursor: string | null }>(
      "GET",
      `api/experiments?limit=${limit}`,
    ),
  experiment: (id: number) => request<Experiment>("GET", `api/experiments/${id}`),
  submit: (config: ExperimentConfig) => request<Experiment>("POST", "api/experiments", config),
  cancel: (id: number) => request<Experiment>("POST", `api/experiments/${id}/cancel`),
  remove: (id: number) => request<unknown>("DELETE", `api/experiments/${id}`),
  runs: (experimentId: number) =>
    request<{ runs: RunSummary[] }>("GET", `api/experiments/${experimentId}/runs`),
  run: (id: number) => request<RunDetail>("GET", `api/runs/${id}`),
  world: (id: number) => request<WorldMessage>("GET", `api/runs/${id}/world`),
  trace: (id: number) => request<Trace>("GET", `api/runs/${id}/trace`),
  events: (id: number) =>
    request<{ run_id: number; events: { t_s: number; robot: number; kind: string; success: boolean }[] }>("GET", `api/runs/${id}/events`),
  paramsDefault: () => request<Record<string, unknown>>("GET", "api/params/default"),
  paramsSchema: () => request<Record<string, unknown>>("GET", "api/params/schema"),
  resultsCsvUrl: (id: number) => `api/experiments/${id}/results.csv`,
};

// ---- Live messages (docs/live.md) ----

export type Point = [number, number];

export interface WorldMessage {
  type?: "world";
  run?: number;
  scenario?: string;
  arena: { width_m: number; height_m: number };
  obstacles: (
    | { shape: "circle"; center_m: Point; radius_m: number }
    | { shape: "polygon"; vertices_m: Point[] }
  )[];
  bins?: { center_m: Point; size_m: number; walls_m?: Point[][] }[];
  bin?: { center_m: Point; size_m: number; walls_m?: Point[][] } | null;
  chargers: { center_m: Point; radius_m: number }[];
  rubbish: Point[];
  robots: number;
  robot_size_m?: [number, number];
  glands: string[];
}

export interface RobotFrame {
  id: number;
  x: number;
  y: number;
  theta: number;
  carrying: boolean;
  beacon: boolean;
  battery: number;
  behaviour: string;
  hormones: Record<string, number>;
  docked?: boolean;
  crashed: boolean;
}

export interface FrameMessage {
  type?: "frame";
  run?: number;
  t_s: number;
  collected: number;
  robots: RobotFrame[];
  rubbish?: Point[];
}
