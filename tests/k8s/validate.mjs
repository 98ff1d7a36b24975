// Validates the manifests `endoswarm plan --k8s-job FILE` writes against the
// official Kubernetes OpenAPI schemas (kubernetes-models), and checks what the
// Job must say about the plan:
//
//   node validate.mjs MANIFESTS PLAN TASKS
//
// TASKS is the Job's expected completions. Exits 1 naming every problem.
import { readFileSync } from "node:fs";
import { ConfigMap, PersistentVolumeClaim, Pod } from "kubernetes-models/v1";
import { Job } from "kubernetes-models/batch/v1";

const [file, planFile, tasksText] = process.argv.slice(2);
if (!file || !planFile || !tasksText) {
  console.error("usage: node validate.mjs MANIFESTS PLAN TASKS");
  process.exit(2);
}
const models = { "v1/ConfigMap": ConfigMap, "v1/PersistentVolumeClaim": PersistentVolumeClaim,
                 "v1/Pod": Pod, "batch/v1/Job": Job };
const plan = JSON.parse(readFileSync(planFile, "utf8"));
const tasks = Number(tasksText);
const problems = [];
const expect = (ok, what) => { if (!ok) problems.push(what); };

// A YAML stream of JSON documents (JSON is YAML): split at the "---" lines.
const text = readFileSync(file, "utf8");
const documents = text.split(/^---$/m).map((d) => d.replace(/^#.*$/gm, "").trim()).filter(Boolean);
const objects = documents.map((d, i) => {
  try { return JSON.parse(d); } catch (e) { problems.push(`document ${i}: ${e.message}`); return null; }
}).filter(Boolean);
for (const object of objects) {
  const key = `${object.apiVersion}/${object.kind}`;
  const Model = models[key];
  if (!Model) { problems.push(`unexpected kind ${key}`); continue; }
  try {
    new Model(object).validate();
  } catch (e) {
    problems.push(`${key} ${object.metadata?.name}: ${e.message}`);
  }
}

const job = objects.find((o) => o.kind === "Job");
expect(job, "no Job");
if (job) {
  const spec = job.spec, pod = spec.template.spec, run = pod.containers[0];
  expect(spec.completionMode === "Indexed", "completionMode is not Indexed");
  expect(spec.completions === tasks, `completions ${spec.completions}, not ${tasks}`);
  expect(spec.parallelism >= 1 && spec.parallelism <= tasks, "parallelism out of range");
  expect(Number.isInteger(spec.backoffLimitPerIndex), "no backoffLimitPerIndex");
  expect(spec.podFailurePolicy?.rules?.some((r) => r.action === "FailIndex" &&
    r.onExitCodes?.operator === "In" && r.onExitCodes.values.includes(2)),
    "no podFailurePolicy rule failing the index on exit code 2");
  expect(pod.restartPolicy === "Never", "restartPolicy is not Never");
  const security = pod.securityContext;
  expect(security.runAsNonRoot === true && security.runAsUser === 10001 &&
         security.runAsGroup === 10001, "not runAsNonRoot with runAsUser/runAsGroup 10001");
  expect(run.resources?.requests?.cpu && run.resources?.requests?.memory, "no resource requests");
  const command = run.command.join(" ");
  const sharded = tasks < plan.runs.length;
  expect(command.includes(sharded ? `--shard $(TASK_INDEX)/${tasks}` : "--index $(TASK_INDEX)"),
    `command '${command}' does not run its ${sharded ? "shard" : "index"}`);
  expect(run.env.some((e) => e.name === "TASK_INDEX" && e.valueFrom?.fieldRef?.fieldPath ===
    "metadata.annotations['batch.kubernetes.io/job-completion-index']"), "no TASK_INDEX");
  // The plan is read from outside the results directory.
  const out = run.command[run.command.indexOf("--out") + 1];
  const planPath = run.command[run.command.indexOf("--plan") + 1];
  expect(!planPath.startsWith(out + "/"), `the plan ${planPath} is inside the results ${out}`);
  const configMap = objects.find((o) => o.kind === "ConfigMap");
  if (planPath.startsWith("/plan/")) {
    expect(configMap && JSON.parse(configMap.data["plan.json"]).id === plan.id,
      "the ConfigMap does not hold the plan");
  }
}
if (problems.length) {
  console.error(`${file}: ${problems.length} problem(s):\n  ` + problems.join("\n  "));
  process.exit(1);
}
console.log(`${file}: ${objects.length} objects valid (kubernetes-models), Job of ${tasks} tasks`);
