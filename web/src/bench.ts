// Measures how fast the live view keeps up with a synthetic swarm (1000 robots
// moving every frame) with requestAnimationFrame: each animation frame parses a
// frame message as /ws sends it (with 7 hormones per robot) and draws it. Gives
// frames per second and the mean time of one parse and one draw.
import type { FrameMessage, WorldMessage } from "./api";
import { ArenaRenderer } from "./arena";

export interface BenchmarkResult {
  robots: number;
  frames: number;
  seconds: number;
  fps: number;
  mean_draw_ms: number;
  mean_parse_ms: number;
  message_bytes: number;
}

/** Draws for `duration_ms`; `keep` leaves the canvas on the page (to look at it). */
export function benchmarkArena(robots = 1000, duration_ms = 3000, keep = false): Promise<BenchmarkResult> {
  document.getElementById("bench-arena")?.remove();
  const canvas = document.createElement("canvas");
  canvas.id = "bench-arena";
  canvas.width = 720;
  canvas.height = 720;
  document.body.append(canvas);
  const side = Math.ceil(Math.sqrt(robots)) * 1.2 + 4;
  const world: WorldMessage = {
    arena: { width_m: side, height_m: side },
    obstacles: [{ shape: "circle", center_m: [side / 4, side / 4], radius_m: 1 }],
    bins: [{ center_m: [side / 2, side / 2], size_m: 2.2, walls_m: [] }],
    chargers: [{ center_m: [1, side - 1], radius_m: 0.5 }],
    rubbish: Array.from({ length: 200 }, (_, i) => [((i * 7.3) % (side - 2)) + 1, ((i * 3.1) % (side - 2)) + 1]),
    robots,
    glands: ["boredom", "hunger"],
  };
  const frame: FrameMessage = {
    t_s: 0,
    collected: 0,
    robots: Array.from({ length: robots }, (_, id) => ({
      id,
      x: 2 + (id % Math.ceil(Math.sqrt(robots))) * 1.2,
      y: 2 + Math.floor(id / Math.ceil(Math.sqrt(robots))) * 1.2,
      theta: id,
      carrying: id % 3 === 0,
      beacon: id % 5 === 0,
      battery: (id % 10) / 10,
      behaviour: "wander",
      hormones: { obstacle: 0.1, crowding: 0.2, sociability: 0.3, hunger: 0.4, energy: 0.5, delivery: 0.6, boredom: 0.7 },
      crashed: id % 97 === 0,
    })),
  };
  const renderer = new ArenaRenderer(canvas);
  const message = JSON.stringify({ type: "frame", run: 1, ...frame });
  return new Promise((resolve) => {
    let frames = 0;
    let drawing_ms = 0;
    let parsing_ms = 0;
    const start = performance.now();
    const step = () => {
      const now = performance.now();
      // Every robot moves a little each frame, as in a live stream.
      frame.t_s += 0.05;
      for (const robot of frame.robots) {
        robot.theta += 0.05;
        robot.x += Math.cos(robot.theta) * 0.02;
        robot.y += Math.sin(robot.theta) * 0.02;
      }
      const parseStart = performance.now();
      const parsed = JSON.parse(message) as FrameMessage;
      parsing_ms += performance.now() - parseStart;
      parsed.robots.length = 0; // the moving swarm below is what gets drawn
      const before = performance.now();
      renderer.draw(world, frame, { followRobot: null, selectedRobot: 0, zoom: 1, centre: null });
      drawing_ms += performance.now() - before;
      ++frames;
      if (now - start < duration_ms) {
        requestAnimationFrame(step);
      } else {
        const seconds = (performance.now() - start) / 1000;
        if (!keep) canvas.remove();
        resolve({
          robots,
          frames,
          seconds,
          fps: frames / seconds,
          mean_draw_ms: drawing_ms / frames,
          mean_parse_ms: parsing_ms / frames,
          message_bytes: message.length,
        });
      }
    };
    requestAnimationFrame(step);
  });
}
