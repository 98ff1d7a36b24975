// Draws the arena to scale on a canvas: walls, obstacles, bin, chargers, rubbish
// and robots (heading, beacon glow, carried rubbish, battery, crashed marked).
// What costs at 1000 robots is not the drawing calls but Chromium rasterising
// them (in software without a GPU): thousands of anti-aliased arcs per frame. So
// the floor, walls, obstacles, bins, chargers and rubbish are drawn once into a
// background that is reused until the view or the rubbish changes, and robots
// drawn small (under 5 px across the body's radius) are stamped from prerendered
// sprites (body, heading in 32 directions, carried rubbish, beacon glow, crash
// cross); larger ones are drawn as paths, batched per colour.
import type { FrameMessage, Point, RobotFrame, WorldMessage } from "./api";

export interface View {
  /** Robot to follow (centre and zoom on), or null for the whole arena. */
  followRobot: number | null;
  /** Robot highlighted (the one whose hormones are charted). */
  selectedRobot: number | null;
  /** Magnification over the whole-arena fit (1). */
  zoom: number;
  /** Arena point at the canvas centre (m), or null for the arena's centre. */
  centre: Point | null;
}

/** What each glyph means, as CSS for a swatch and words (the run view's legend). */
export function legendEntries(): [string, string][] {
  return [
    [`background:${colours.robot};border-radius:50%`, "robot (white line: heading)"],
    [`background:${colours.robotCarrying};border-radius:50%`, "robot carrying rubbish (dot at the gripper)"],
    [`background:${colours.beacon};border-radius:50%;box-shadow:0 0 0 3px ${colours.beacon}`, "beacon on (yellow glow)"],
    [`background:linear-gradient(45deg,transparent 40%,${colours.crashed} 40%,${colours.crashed} 60%,transparent 60%)`, "stopped: crashed or battery empty (red cross)"],
    [`border:2px solid ${colours.selected};border-radius:50%`, "selected robot (pink ring)"],
    [`background:linear-gradient(90deg,${colours.batteryOk} 70%,#0003 70%)`, "battery (under a robot drawn large; red below 25 %)"],
    [`background:${colours.rubbish};border-radius:50%`, "rubbish on the floor"],
    [`background:${colours.binFill};border:2px solid ${colours.bin}`, "bin: drop zone and walls"],
    [`background:rgba(224,161,0,0.2);border:2px solid ${colours.charger};border-radius:50%`, "charger"],
    [`background:${colours.obstacle}`, "obstacle"],
  ];
}

const colours = {
  floor: "#f7f5ef",
  wall: "#333",
  obstacle: "#8d8a80",
  bin: "#2f6f3e",
  binFill: "rgba(47,111,62,0.12)",
  charger: "#e0a100",
  rubbish: "#7a4b22",
  robot: "#2561b8",
  robotCarrying: "#7a2fb8",
  heading: "#fff",
  beacon: "rgba(255,196,0,0.35)",
  crashed: "#d11",
  selected: "#ff2d8a",
  batteryLow: "#d11",
  batteryOk: "#2a9d3a",
};

export class ArenaRenderer {
  private readonly context: CanvasRenderingContext2D;
  /** Pixels per metre of the last draw. */
  scale = 1;
  private offsetX = 0;
  private offsetY = 0;
  private background: {
    canvas: HTMLCanvasElement;
    key: string;
    world: WorldMessage;
    rubbish: Point[];
    scale: number;
    offsetX: number;
    offsetY: number;
  } | null = null;
  /** Until when (performance.now()) the view is being zoomed or panned. */
  interactingUntil = 0;
  /** Sprites by body radius (quantised): a wheel zoom passes through a few sizes, each built once. */
  private readonly sprites = new Map<number, Sprites>();
  /** The robots of the frame being drawn that fall on the canvas (reused: no allocation per draw). */
  private readonly visible: RobotFrame[] = [];

  constructor(private readonly canvas: HTMLCanvasElement) {
    const context = canvas.getContext("2d", { alpha: false });
    if (!context) throw new Error("no 2D canvas");
    this.context = context;
  }

  /** Converts a canvas pixel to arena metres (for picking a robot by clicking). */
  toArena(pixelX: number, pixelY: number): Point {
    return [(pixelX - this.offsetX) / this.scale, (this.offsetY - pixelY) / this.scale];
  }

  /** The robot nearest a canvas pixel within a few pixels, or null. */
  pick(frame: FrameMessage | null, pixelX: number, pixelY: number): number | null {
    if (!frame) return null;
    const [x, y] = this.toArena(pixelX, pixelY);
    let best: RobotFrame | null = null;
    let bestDistance = 12 / this.scale;
    for (const robot of frame.robots) {
      const distance = Math.hypot(robot.x - x, robot.y - y);
      if (distance < bestDistance) {
        best = robot;
        bestDistance = distance;
      }
    }
    return best ? best.id : null;
  }

  /** The arena point at the canvas centre and the pixels per metre for `view`. */
  private layout(world: WorldMessage, frame: FrameMessage | null, view: View): { centre: Point; scale: number } {
    const fit = Math.min(this.canvas.width / world.arena.width_m, this.canvas.height / world.arena.height_m) * 0.96;
    const followed = view.followRobot !== null ? frame?.robots.find((r) => r.id === view.followRobot) : undefined;
    const centre: Point = followed ? [followed.x, followed.y] : (view.centre ?? [world.arena.width_m / 2, world.arena.height_m / 2]);
    return { centre, scale: fit * view.zoom };
  }

  /** Sets `view` to `zoom`, keeping the arena point under canvas pixel (x, y) there. */
  zoomAbout(world: WorldMessage, frame: FrameMessage | null, view: View, pixelX: number, pixelY: number, zoom: number): void {
    const before = this.layout(world, frame, view);
    const following = view.followRobot !== null && before.centre !== view.centre;
    const dx = (pixelX - this.canvas.width / 2) / before.scale, dy = (pixelY - this.canvas.height / 2) / before.scale;
    const target: Point = [before.centre[0] + dx, before.centre[1] - dy];
    view.zoom = zoom;
    if (following) return; // the followed robot stays in the centre
    const after = this.layout(world, frame, view);
    view.centre = [target[0] - dx * (before.scale / after.scale), target[1] + dy * (before.scale / after.scale)];
  }

  /** Moves the view by (dx, dy) canvas pixels (a drag). */
  panBy(world: WorldMessage, frame: FrameMessage | null, view: View, dx: number, dy: number): void {
    const { centre, scale } = this.layout(world, frame, view);
    view.centre = [centre[0] - dx / scale, centre[1] + dy / scale];
  }

  draw(world: WorldMessage, frame: FrameMessage | null, view: View): void {
    const { canvas, context: g } = this;
    const width = canvas.width;
    const height = canvas.height;
    const { centre, scale } = this.layout(world, frame, view);
    this.scale = scale;
    this.offsetX = width / 2 - centre[0] * scale;
    this.offsetY = height / 2 + centre[1] * scale;
    const s = this.scale;
    const px = (x: number) => this.offsetX + x * s;
    const py = (y: number) => this.offsetY - y * s;

    // The background: drawn afresh only when the view or the rubbish changed.
    const rubbish = frame?.rubbish ?? world.rubbish;
    const key = `${width}x${height} ${s} ${this.offsetX} ${this.offsetY}`;
    const cached = this.background;
    const stale = !cached || cached.key !== key || cached.world !== world || !samePoints(cached.rubbish, rubbish);
    if (stale && cached && cached.world === world && performance.now() < this.interactingUntil) {
      // While the view is being zoomed or panned: the last background, scaled and
      // moved (a blit instead of redrawing every piece of rubbish, even when a
      // piece was picked up meanwhile); drawn sharp again once the interaction
      // pauses (live.ts asks for that draw).
      const k = s / cached.scale;
      g.fillStyle = "#ddd";
      g.fillRect(0, 0, width, height);
      g.setTransform(k, 0, 0, k, this.offsetX - cached.offsetX * k, this.offsetY - cached.offsetY * k);
      g.drawImage(cached.canvas, 0, 0);
      g.setTransform(1, 0, 0, 1, 0, 0);
      if (frame) this.drawRobots(world, frame, view, px, py);
      return;
    }
    if (stale) {
      const canvas = cached?.canvas ?? document.createElement("canvas");
      canvas.width = width;
      canvas.height = height;
      const background = canvas.getContext("2d", { alpha: false });
      if (!background) throw new Error("no 2D canvas");
      drawBackground(background, world, rubbish, width, height, s, this.offsetX, this.offsetY);
      this.background = { canvas, key, world, rubbish, scale: s, offsetX: this.offsetX, offsetY: this.offsetY };
    }
    g.drawImage(this.background!.canvas, 0, 0);

    if (frame) this.drawRobots(world, frame, view, px, py);
  }

  private drawRobots(
    world: WorldMessage,
    frame: FrameMessage,
    view: View,
    px: (x: number) => number,
    py: (y: number) => number,
  ): void {
    const g = this.context;
    const s = this.scale;
    const radius = Math.max(2.5, ((world.robot_size_m?.[0] ?? 0.45) / 2) * s);
    // Only the robots on the canvas (zoomed in, most of large1000's are not).
    const margin = radius * 2.5 + 2;
    const all = frame.robots;
    const robots = this.visible;
    robots.length = 0;
    const left = -margin, right = this.canvas.width + margin, top = -margin, bottom = this.canvas.height + margin;
    for (const r of all) {
      const x = px(r.x), y = py(r.y);
      if (x >= left && x <= right && y >= top && y <= bottom) robots.push(r);
    }
    if (radius < 5) {
      this.stampRobots(robots, radius, px, py);
      this.drawSelected(all, view, radius, px, py);
      return;
    }

    // Beacon glow under everything.
    g.fillStyle = colours.beacon;
    g.beginPath();
    for (const r of robots) {
      if (!r.beacon) continue;
      g.moveTo(px(r.x) + radius * 2.2, py(r.y));
      g.arc(px(r.x), py(r.y), radius * 2.2, 0, 2 * Math.PI);
    }
    g.fill();

    // Bodies, by colour.
    for (const carrying of [false, true]) {
      g.fillStyle = carrying ? colours.robotCarrying : colours.robot;
      g.beginPath();
      for (const r of robots) {
        if (r.carrying !== carrying) continue;
        g.moveTo(px(r.x) + radius, py(r.y));
        g.arc(px(r.x), py(r.y), radius, 0, 2 * Math.PI);
      }
      g.fill();
    }

    // Headings.
    g.strokeStyle = colours.heading;
    g.lineWidth = Math.max(1, radius / 4);
    g.beginPath();
    for (const r of robots) {
      g.moveTo(px(r.x), py(r.y));
      g.lineTo(px(r.x + Math.cos(r.theta) * (radius / s)), py(r.y + Math.sin(r.theta) * (radius / s)));
    }
    g.stroke();

    // Carried rubbish: a dot at the gripper.
    g.fillStyle = colours.rubbish;
    g.beginPath();
    const dot = Math.max(1.5, radius * 0.35);
    for (const r of robots) {
      if (!r.carrying) continue;
      const gx = px(r.x + Math.cos(r.theta) * ((radius * 1.15) / s));
      const gy = py(r.y + Math.sin(r.theta) * ((radius * 1.15) / s));
      g.moveTo(gx + dot, gy);
      g.arc(gx, gy, dot, 0, 2 * Math.PI);
    }
    g.fill();

    // Battery: a bar under each robot when drawn large enough to read.
    if (radius >= 5) {
      const barW = radius * 2;
      const barH = Math.max(2, radius / 4);
      for (const r of robots) {
        const x0 = px(r.x) - radius;
        const y0 = py(r.y) + radius + 2;
        g.fillStyle = "#0003";
        g.fillRect(x0, y0, barW, barH);
        g.fillStyle = r.battery < 0.25 ? colours.batteryLow : colours.batteryOk;
        g.fillRect(x0, y0, barW * Math.max(0, Math.min(1, r.battery)), barH);
      }
    }

    // Crashed robots: a red cross.
    g.strokeStyle = colours.crashed;
    g.lineWidth = Math.max(1.5, radius / 3);
    g.beginPath();
    for (const r of robots) {
      if (!r.crashed) continue;
      const x = px(r.x);
      const y = py(r.y);
      g.moveTo(x - radius, y - radius);
      g.lineTo(x + radius, y + radius);
      g.moveTo(x + radius, y - radius);
      g.lineTo(x - radius, y + radius);
    }
    g.stroke();

    this.drawSelected(all, view, radius, px, py);
  }

  // Small robots from sprites: glows, then bodies, then crash crosses, each robot
  // at a whole pixel (no resampling).
  private stampRobots(robots: RobotFrame[], radius: number, px: (x: number) => number, py: (y: number) => number): void {
    const g = this.context;
    // Sprite sizes in steps of 1/8 px (a robot at most 1/16 px off its size).
    const size = Math.round(radius * 8) / 8;
    let sprites = this.sprites.get(size);
    if (!sprites) {
      if (this.sprites.size >= 24) this.sprites.clear();
      this.sprites.set(size, (sprites = new Sprites(size)));
    }
    const cell = sprites.cell;
    const half = cell / 2;
    g.imageSmoothingEnabled = false;
    for (const r of robots) {
      if (r.beacon) g.drawImage(sprites.canvas, 0, sprites.glowRow * cell, cell, cell, Math.round(px(r.x) - half), Math.round(py(r.y) - half), cell, cell);
    }
    for (const r of robots) {
      const row = r.carrying ? 1 : 0;
      g.drawImage(sprites.canvas, sprites.column(r.theta) * cell, row * cell, cell, cell, Math.round(px(r.x) - half), Math.round(py(r.y) - half), cell, cell);
    }
    for (const r of robots) {
      if (r.crashed) g.drawImage(sprites.canvas, cell, sprites.glowRow * cell, cell, cell, Math.round(px(r.x) - half), Math.round(py(r.y) - half), cell, cell);
    }
    g.imageSmoothingEnabled = true;
  }

  private drawSelected(robots: RobotFrame[], view: View, radius: number, px: (x: number) => number, py: (y: number) => number): void {
    const g = this.context;
    // The selected robot: a ring.
    const selected = view.selectedRobot !== null ? robots.find((r) => r.id === view.selectedRobot) : undefined;
    if (selected) {
      g.strokeStyle = colours.selected;
      g.lineWidth = 2;
      g.beginPath();
      g.arc(px(selected.x), py(selected.y), radius * 1.8, 0, 2 * Math.PI);
      g.stroke();
    }
  }
}

// The floor, walls, obstacles, bins, chargers and the rubbish on the floor.
function drawBackground(
  g: CanvasRenderingContext2D,
  world: WorldMessage,
  rubbish: Point[],
  width: number,
  height: number,
  s: number,
  offsetX: number,
  offsetY: number,
): void {
  const px = (x: number) => offsetX + x * s;
  const py = (y: number) => offsetY - y * s;
  const arenaW = world.arena.width_m;
  const arenaH = world.arena.height_m;
  g.fillStyle = "#ddd";
  g.fillRect(0, 0, width, height);
  g.fillStyle = colours.floor;
  g.fillRect(px(0), py(arenaH), arenaW * s, arenaH * s);
  g.strokeStyle = colours.wall;
  g.lineWidth = Math.max(2, 0.2 * s);
  g.strokeRect(px(0), py(arenaH), arenaW * s, arenaH * s);

  // Obstacles.
  g.fillStyle = colours.obstacle;
  g.beginPath();
  for (const obstacle of world.obstacles) {
    if (obstacle.shape === "circle") {
      g.moveTo(px(obstacle.center_m[0]) + obstacle.radius_m * s, py(obstacle.center_m[1]));
      g.arc(px(obstacle.center_m[0]), py(obstacle.center_m[1]), obstacle.radius_m * s, 0, 2 * Math.PI);
    } else {
      polygon(g, obstacle.vertices_m, px, py);
    }
  }
  g.fill();

  // Bins: the drop zone and its walls.
  const bins = world.bins ?? (world.bin ? [world.bin] : []);
  for (const bin of bins) {
    const half = bin.size_m / 2;
    g.fillStyle = colours.binFill;
    g.fillRect(px(bin.center_m[0] - half), py(bin.center_m[1] + half), bin.size_m * s, bin.size_m * s);
    g.fillStyle = colours.bin;
    g.beginPath();
    for (const wall of bin.walls_m ?? []) polygon(g, wall, px, py);
    g.fill();
  }

  // Chargers.
  g.strokeStyle = colours.charger;
  g.fillStyle = "rgba(224,161,0,0.2)";
  g.lineWidth = 2;
  for (const charger of world.chargers) {
    g.beginPath();
    g.arc(px(charger.center_m[0]), py(charger.center_m[1]), charger.radius_m * s, 0, 2 * Math.PI);
    g.fill();
    g.stroke();
  }

  // Rubbish still on the floor (the frame's list when it has one).
  // Only the pieces on the canvas: zoomed in, most of large1000's 3000 are not.
  const rubbishRadius = Math.max(2, 0.08 * s);
  g.fillStyle = colours.rubbish;
  g.beginPath();
  for (const [x, y] of rubbish) {
    const cx = px(x), cy = py(y);
    if (cx < -rubbishRadius || cy < -rubbishRadius || cx > width + rubbishRadius || cy > height + rubbishRadius) continue;
    g.moveTo(cx + rubbishRadius, cy);
    g.arc(cx, cy, rubbishRadius, 0, 2 * Math.PI);
  }
  g.fill();
}

function samePoints(a: Point[], b: Point[]): boolean {
  if (a === b) return true;
  if (a.length !== b.length) return false;
  for (let i = 0; i < a.length; ++i) if (a[i][0] !== b[i][0] || a[i][1] !== b[i][1]) return false;
  return true;
}

const headings = 32;

// Prerendered robots of one size: row 0 a body and its heading line in each of
// `headings` directions, row 1 the same carrying (purple, rubbish at the
// gripper), row 2 the beacon glow (column 0) and the crash cross (column 1).
class Sprites {
  /** A bitmap, not a canvas: stamping from a canvas snapshots it on every call. */
  readonly canvas: ImageBitmap;
  readonly cell: number;
  readonly glowRow = 2;

  constructor(readonly radius: number) {
    this.cell = Math.ceil(radius * 2.2) * 2 + 2;
    const canvas = new OffscreenCanvas(this.cell * headings, this.cell * 3);
    const g = canvas.getContext("2d");
    if (!g) throw new Error("no 2D canvas");
    const c = this.cell / 2;
    for (let row = 0; row < 2; ++row) {
      const carrying = row === 1;
      for (let column = 0; column < headings; ++column) {
        const theta = (column * 2 * Math.PI) / headings;
        const x = column * this.cell + c;
        const y = row * this.cell + c;
        g.fillStyle = carrying ? colours.robotCarrying : colours.robot;
        g.beginPath();
        g.arc(x, y, radius, 0, 2 * Math.PI);
        g.fill();
        // y grows downwards on the canvas: the heading's sine is negated.
        g.strokeStyle = colours.heading;
        g.lineWidth = Math.max(1, radius / 4);
        g.beginPath();
        g.moveTo(x, y);
        g.lineTo(x + Math.cos(theta) * radius, y - Math.sin(theta) * radius);
        g.stroke();
        if (carrying) {
          const dot = Math.max(1.5, radius * 0.35);
          g.fillStyle = colours.rubbish;
          g.beginPath();
          g.arc(x + Math.cos(theta) * radius * 1.15, y - Math.sin(theta) * radius * 1.15, dot, 0, 2 * Math.PI);
          g.fill();
        }
      }
    }
    const y = this.glowRow * this.cell + c;
    g.fillStyle = colours.beacon;
    g.beginPath();
    g.arc(c, y, radius * 2.2, 0, 2 * Math.PI);
    g.fill();
    const x = this.cell + c;
    g.strokeStyle = colours.crashed;
    g.lineWidth = Math.max(1.5, radius / 3);
    g.beginPath();
    g.moveTo(x - radius, y - radius);
    g.lineTo(x + radius, y + radius);
    g.moveTo(x + radius, y - radius);
    g.lineTo(x - radius, y + radius);
    g.stroke();
    this.canvas = canvas.transferToImageBitmap();
  }

  /** The column of the direction nearest `theta`. */
  column(theta: number): number {
    const turns = theta / (2 * Math.PI);
    return (((Math.round((turns - Math.floor(turns)) * headings)) % headings) + headings) % headings;
  }
}

function polygon(
  g: CanvasRenderingContext2D,
  vertices: Point[],
  px: (x: number) => number,
  py: (y: number) => number,
): void {
  if (vertices.length === 0) return;
  g.moveTo(px(vertices[0][0]), py(vertices[0][1]));
  for (let i = 1; i < vertices.length; ++i) g.lineTo(px(vertices[i][0]), py(vertices[i][1]));
  g.closePath();
}
