// The experiments list: status, progress bar and ETA, cancel, delete (asked
// first), CSV download, results, compare, and each experiment's runs (watch live
// or replay). Refreshed every second; when the server cannot be reached the
// refresh backs off (2, 4, 8 … 30 s) and says so; nothing runs once the page is left.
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
  const confirmText = element("p", { id: "confirm-text" });
  const confirmDialog = element(
    "dialog",
    { id: "confirm-delete", "aria-labelledby": "confirm-title", "aria-describedby": "confirm-text" },
    element("h3", { id: "confirm-title" }, "Delete the experiment?"),
    confirmText,
    element(
      "form",
      { method: "dialog", class: "actions" },
      element("button", { id: "confirm-cancel", value: "keep", type: "submit" }, "Keep it"),
      element("button", { id: "confirm-ok", value: "delete", type: "submit", class: "danger" }, "Delete"),
    ),
  ) as HTMLDialogElement;
  const compareButton = element("button", { id: "compare", type: "button", disabled: "" }, "Compare selected") as HTMLButtonElement;
  const selected = new Set<number>();
  const updateCompare = () => {
    compareButton.disabled = selected.size < 2;
    compareButton.textContent = selected.size >= 2 ? `Compare ${[...selected].sort((a, b) => a - b).join(", ")}` : "Compare selected (2 or more)";
  };
  compareButton.addEventListener("click", () => {
    window.location.hash = `#/compare/${[...selected].sort((a, b) => a - b).join(",")}`;
  });
  updateCompare();
  root.append(
    element("h2", {}, "Experiments"),
    message,
    element("div", { class: "actions" }, compareButton),
    element("div", { class: "table-box", tabindex: "0", role: "region", "aria-label": "Experiments table" }, table),
    confirmDialog,
  );
  const expanded = new Set<number>();
  let closed = false;
  let refreshing = false;
  let again = false;
  let failures = 0;
  let timer = 0;

  // Asks before deleting; resolves true when the user confirms.
  const confirmDelete = (experiment: Experiment) =>
    new Promise<boolean>((resolve) => {
      const p = experiment.progress;
      confirmText.textContent =
        `Experiment ${experiment.id}${experiment.name ? ` (${experiment.name})` : ""}: ` +
        (p.runs_total === 1 ? "its run, its results, events and trace" : `its ${p.runs_total} runs, their results, events and traces`) +
        " are removed for good.";
      confirmDialog.returnValue = "";
      confirmDialog.addEventListener("close", () => resolve(confirmDialog.returnValue === "delete"), { once: true });
      confirmDialog.showModal();
      (confirmDialog.querySelector("#confirm-cancel") as HTMLButtonElement).focus();
    });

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
      failures = 0;
      await render(table, experiments, expanded, selected, {
        refresh,
        report: (text) => (message.textContent = text),
        confirmDelete,
        selectionChanged: updateCompare,
      });
    } catch (error) {
      ++failures;
      if (!closed) message.textContent = `Could not load the experiments (${error instanceof Error ? error.message : error}); trying again in ${delay() / 1000} s.`;
    } finally {
      refreshing = false;
      if (again && !closed) {
        again = false;
        void refresh();
      }
    }
  };
  // 1 s while the server answers; 2, 4, 8 … at most 30 s after failures.
  const delay = () => (failures === 0 ? 1000 : Math.min(30000, 1000 * 2 ** failures));
  const schedule = () => {
    if (closed) return;
    timer = window.setTimeout(async () => {
      await refresh();
      schedule();
    }, delay());
  };
  (window as unknown as { endoswarmListDelay: () => number }).endoswarmListDelay = delay;

  // Lifecycle messages (a run started or finished) refresh at once; a timer
  // keeps progress and ETA moving between them.
  const socket = openLiveSocket();
  socket.addEventListener("open", () => socket.send(JSON.stringify({ type: "subscribe", lifecycle: true })));
  socket.addEventListener("message", (event) => {
    if (JSON.parse(String(event.data)).type === "status") void refresh();
  });
  void refresh().then(schedule);
  return {
    close() {
      closed = true;
      window.clearTimeout(timer);
      socket.close();
      if (confirmDialog.open) confirmDialog.close();
    },
  };
}

interface RenderActions {
  refresh: () => Promise<void>;
  report: (text: string) => void;
  confirmDelete: (experiment: Experiment) => Promise<boolean>;
  selectionChanged: () => void;
}

async function render(
  table: HTMLElement,
  experiments: Experiment[],
  expanded: Set<number>,
  selected: Set<number>,
  { refresh, report, confirmDelete, selectionChanged }: RenderActions,
): Promise<void> {
  const header = element(
    "tr",
    {},
    ...["compare", "id", "name", "scenario", "robots", "status", "progress", "ETA", "actions"].map((h) => element("th", { scope: "col" }, h)),
  );
  // Forget selections of experiments that are gone.
  for (const id of [...selected]) if (!experiments.some((e) => e.id === id)) selected.delete(id);
  selectionChanged();
  const rows: HTMLElement[] = [header];
  for (const experiment of experiments) {
    const p = experiment.progress;
    // A cancelled experiment's bar shows the runs that ran, not the ones cancelled.
    const ran = p.runs_succeeded + p.runs_failed;
    const fraction = experiment.status === "cancelled" ? (p.runs_total ? ran / p.runs_total : 0) : (p.fraction ?? 0);
    const progressText =
      experiment.status === "cancelled"
        ? ` ${ran}/${p.runs_total} ran, ${p.runs_cancelled} cancelled`
        : ` ${p.runs_done}/${p.runs_total}${p.runs_failed ? `, ${p.runs_failed} failed` : ""}`;
    const progress = element("progress", { max: "1", value: String(fraction), "aria-label": `progress of experiment ${experiment.id}` });
    const act = (label: string, action: () => Promise<unknown>, enabled = true, ask?: () => Promise<boolean>) => {
      const button = element("button", { type: "button", class: `action-${label.toLowerCase()}`, "aria-label": `${label} experiment ${experiment.id}` }, label);
      if (!enabled) button.setAttribute("disabled", "");
      button.addEventListener("click", async () => {
        if (ask && !(await ask())) return;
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
    const runsButton = element(
      "button",
      { type: "button", class: "action-runs", "aria-expanded": String(expanded.has(experiment.id)), "aria-label": `runs of experiment ${experiment.id}` },
      expanded.has(experiment.id) ? "Hide runs" : "Runs",
    );
    const pick = element("input", { type: "checkbox", class: "compare-pick", "aria-label": `compare experiment ${experiment.id}` }) as HTMLInputElement;
    pick.checked = selected.has(experiment.id);
    pick.addEventListener("change", () => {
      if (pick.checked) selected.add(experiment.id);
      else selected.delete(experiment.id);
      selectionChanged();
    });
    runsButton.addEventListener("click", () => {
      if (expanded.has(experiment.id)) expanded.delete(experiment.id);
      else expanded.add(experiment.id);
      void refresh();
    });
    rows.push(
      element(
        "tr",
        { "data-experiment": String(experiment.id), "data-status": experiment.status },
        element("td", {}, pick),
        element("td", {}, String(experiment.id)),
        element("td", {}, experiment.name ?? ""),
        element("td", {}, experiment.config.scenario),
        element("td", {}, `${experiment.config.robot_counts.join(", ")} × ${experiment.config.runs_per_count}`),
        element("td", {}, element("span", { class: `badge status-${experiment.status}` }, experiment.status)),
        element("td", { class: "progress" }, progress, progressText),
        element("td", {}, active ? formatSeconds(p.eta_s) : ""),
        element(
          "td",
          { class: "actions" },
          element("a", { href: `#/results/${experiment.id}`, class: "action-results", "aria-label": `results of experiment ${experiment.id}` }, "Results"),
          runsButton,
          element("a", { href: api.resultsCsvUrl(experiment.id), download: `experiment-${experiment.id}-results.csv`, class: "action-csv", "aria-label": `results of experiment ${experiment.id} as CSV` }, "CSV"),
          act("Cancel", () => api.cancel(experiment.id), active),
          act("Delete", () => api.remove(experiment.id), !active, () => confirmDelete(experiment)),
        ),
      ),
    );
    if (expanded.has(experiment.id)) {
      const { runs } = await api.runs(experiment.id);
      const cell = element("td", { colspan: "9" });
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
  if (experiments.length === 0) rows.push(element("tr", {}, element("td", { colspan: "9" }, "No experiments yet.")));
  // Keep the keyboard focus on the same control across the refresh.
  const focused = document.activeElement as HTMLElement | null;
  const focusRow = focused && table.contains(focused) ? focused.closest("tr")?.getAttribute("data-experiment") : null;
  const focusClass = focused?.className;
  table.replaceChildren(...rows);
  if (focusRow && focusClass) {
    const again = table.querySelector<HTMLElement>(`tr[data-experiment="${focusRow}"] .${CSS.escape(focusClass.split(" ")[0])}`);
    again?.focus();
  }
}
