// The dashboard's entry: hash routes to the submit form, the experiments list,
// a run's live/replay view and an experiment's results.
import "./style.css";
import { setToken, token } from "./api";
import { benchmarkArena } from "./bench";
import { benchmarkCompare, showCompare } from "./compare";
import { showExperiments } from "./experiments";
import { liveStats, showRun } from "./live";
import { showResults } from "./results";
import { showSubmit } from "./submit";

const app = document.getElementById("app")!;
let current: { close(): void } | null = null;

function route(): void {
  current?.close();
  current = null;
  const [, page = "experiments", id] = (window.location.hash || "#/experiments").split("/");
  for (const link of document.querySelectorAll<HTMLAnchorElement>("nav a")) {
    link.classList.toggle("active", link.dataset.route === page);
  }
  document.body.dataset.page = page;
  switch (page) {
    case "submit":
      void showSubmit(
        app,
        () => (window.location.hash = "#/experiments"),
        (runId) => (window.location.hash = `#/run/${runId}`),
      );
      break;
    case "run":
      current = showRun(app, Number(id));
      break;
    case "compare":
      current = showCompare(app, id);
      break;
    case "results":
      current = showResults(app, Number(id));
      break;
    default:
      current = showExperiments(app);
  }
}

const tokenInput = document.getElementById("token") as HTMLInputElement;
tokenInput.value = token();
tokenInput.addEventListener("change", () => setToken(tokenInput.value.trim()));
window.addEventListener("hashchange", route);
route();

// For the browser tests: the 1000-robot drawing benchmark and the run view's costs.
(window as unknown as { endoswarm: object }).endoswarm = { benchmarkArena, benchmarkCompare, liveStats };
