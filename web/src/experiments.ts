// The experiments list: status, progress bar and ETA, cancel, delete, CSV
// download, results, and each experiment's runs (watch live or replay).
import { api, type Experiment } from "./api";
import { element, formatSeconds } from "./dom";
import { openLiveSocket } from "./live";

export interface ListHandle {
  close(): void;
}

export function showExperiments(root: HTMLElement): ListHandle {
  root.replaceChildren();
  const table = element("table", { id: "experiments", class: "list" });
  const message = element("div", { class: "error", role: "alert" });
  root.append(element("h2", {}, "Experiments"), message, table);
  const expanded = new Set<number>();
  let closed = false;
  let refreshing = false;
  let again = false;

  const refresh = async () => {
    if (refreshing) {
      again = true;
      return;
    }
    refreshing = true;
    try {
      const { experiments } = await api.experiments();
      if (closed) return;
      message.textContent = "";
      await render(table, experiments, expanded, refresh, (text) => (message.textContent = text));
    } catch (error) {
      message.textContent = `Could not load the experiments: ${error}`;
    } finally {
      refreshing = false;
      if (again && !closed) {
        again = false;
        void refresh();
      }
    }
  };

  // Lifecycle messages (a run started or finished) refresh at once; a timer
  // keeps progress and ETA moving between them.
  const socket = openLiveSocket();
  socket.addEventListener("open", () => socket.send(JSON.stringify({ type: "subscribe", lifecycle: true })));
  socket.addEventListener("message", (event) => {
    if (JSON.parse(String(event.data)).type === "status") void refresh();
  });
  const timer = window.setInterval(() => void refresh(), 1000);
  void refresh();
  return {
    close() {
      closed = true;
      window.clearInterval(timer);
      socket.close();
    },
  };
}

async function render(
  table: HTMLElement,
  experiments: Experiment[],
  expanded: Set<number>,
  refresh: () => Promise<void>,
  report: (text: string) => void,
): Promise<void> {
  const header = element(
    "tr",
    {},
    ...["id", "name", "scenario", "robots", "status", "progress", "ETA", ""].map((h) => element("th", {}, h)),
  );
  const rows: HTMLElement[] = [header];
  for (const experiment of experiments) {
    const p = experiment.progress;
    const progress = element("progress", { max: "1", value: String(p.fraction ?? 0) });
    const act = (label: string, action: () => Promise<unknown>, enabled = true) => {
      const button = element("button", { type: "button", class: `action-${label.toLowerCase()}` }, label);
      if (!enabled) button.setAttribute("disabled", "");
      button.addEventListener("click", async () => {
        try {
          await action();
        } catch (error) {
          report(`${label} experiment ${experiment.id}: ${error}`);
        }
        await refresh();
      });
      return button;
    };
    const active = experiment.status === "queued" || experiment.status === "running";
    const runsButton = element("button", { type: "button", class: "action-runs" }, expanded.has(experiment.id) ? "Hide runs" : "Runs");
    runsButton.addEventListener("click", () => {
      if (expanded.has(experiment.id)) expanded.delete(experiment.id);
      else expanded.add(experiment.id);
      void refresh();
    });
    rows.push(
      element(
        "tr",
        { "data-experiment": String(experiment.id), "data-status": experiment.status },
        element("td", {}, String(experiment.id)),
        element("td", {}, experiment.name ?? ""),
        element("td", {}, experiment.config.scenario),
        element("td", {}, `${experiment.config.robot_counts.join(", ")} × ${experiment.config.runs_per_count}`),
        element("td", {}, element("span", { class: `badge status-${experiment.status}` }, experiment.status)),
        element("td", {}, progress, ` ${p.runs_done}/${p.runs_total}`),
        element("td", {}, active ? formatSeconds(p.eta_s) : ""),
        element(
          "td",
          { class: "actions" },
          element("a", { href: `#/results/${experiment.id}`, class: "action-results" }, "Results"),
          runsButton,
          element("a", { href: api.resultsCsvUrl(experiment.id), download: `experiment-${experiment.id}-results.csv`, class: "action-csv" }, "CSV"),
          act("Cancel", () => api.cancel(experiment.id), active),
          act("Delete", () => api.remove(experiment.id), !active),
        ),
      ),
    );
    if (expanded.has(experiment.id)) {
      const { runs } = await api.runs(experiment.id);
      const cell = element("td", { colspan: "8" });
      const list = element("ul", { class: "runs" });
      for (const run of runs) {
        const verb = run.status === "queued" || run.status === "running" ? "watch" : "replay";
        list.append(
          element(
            "li",
            {},
            element("a", { href: `#/run/${run.id}` }, `run ${run.id}`),
            ` ${run.robots} robots, repetition ${run.repetition}, seed ${run.seed}: ${run.status}`,
            run.status === "running" ? ` ${(run.progress * 100).toFixed(0)}%` : "",
            " ",
            element("a", { href: `#/run/${run.id}` }, verb),
            run.error ? element("span", { class: "error" }, ` ${run.error}`) : null,
          ),
        );
      }
      cell.append(list);
      rows.push(element("tr", { class: "runs-row" }, cell));
    }
  }
  if (experiments.length === 0) rows.push(element("tr", {}, element("td", { colspan: "8" }, "No experiments yet.")));
  table.replaceChildren(...rows);
}
