// `endoswarm plan`: expands a sweep (from flags, or from the JSON body of
// POST /api/experiments) into a self-contained plan file for a cluster's job
// array, and prints how many runs it holds.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "cli/commands.hpp"
#include "cli/experiment_flags.hpp"
#include "cli/plan.hpp"
#include "endoswarm/controller/params.hpp"
#include "endoswarm/sim/experiment.hpp"
#include "endoswarm/sim/scenario.hpp"

namespace endoswarm::cli {
namespace {

struct PlanOptions {
  std::string experiment_file;
  ExperimentFlags experiment;
  std::string out;
  // --k8s-job
  std::string k8s_job;
  std::size_t k8s_tasks = 0;  // 0: min(runs, 1000)
  std::size_t k8s_parallelism = 8;
  std::string k8s_image = "endoswarm:latest";
  std::string k8s_storage_class;
};

// Kubernetes' own limits that the manifests must respect.
constexpr std::size_t k8s_max_completions = 100000;  // with backoffLimitPerIndex
constexpr std::size_t k8s_configmap_bytes = 1000 * 1000;  // a ConfigMap's data, with room

bool is_dns_label(const std::string& name) {
  if (name.empty() || name.size() > 63) return false;
  for (const char c : name)
    if (!((c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '-')) return false;
  return name.front() != '-' && name.back() != '-';
}

// The manifests of `--k8s-job FILE`: the plan (a ConfigMap, or on the volume
// when larger than a ConfigMap holds), the results volume, a pod to copy
// results out, and the Indexed Job. JSON documents in one YAML stream.
std::string k8s_manifests(const Plan& plan, const std::string& plan_text, const PlanOptions& o) {
  using nlohmann::json;
  const std::size_t runs = plan.runs.size();
  const std::size_t tasks = o.k8s_tasks ? o.k8s_tasks : std::min<std::size_t>(runs, 1000);
  if (tasks > runs || tasks > k8s_max_completions)
    throw UsageError("--k8s-tasks: must be from 1 to the plan's " + std::to_string(runs) +
                     " runs and at most " + std::to_string(k8s_max_completions) +
                     " (Kubernetes' limit for an Indexed Job with backoffLimitPerIndex)");
  if (o.k8s_parallelism < 1 || o.k8s_parallelism > 10000)
    throw UsageError("--k8s-parallelism: must be from 1 to 10000");
  if (o.k8s_image.empty() || o.k8s_image.size() > 512 ||
      o.k8s_image.find_first_of(" \t\n\"'") != std::string::npos)
    throw UsageError("--k8s-image: must be an image reference without spaces or quotes");
  if (!o.k8s_storage_class.empty() && !is_dns_label(o.k8s_storage_class))
    throw UsageError("--k8s-storage-class: must be a storage class name (a-z, 0-9, -)");
  const bool plan_in_configmap = plan_text.size() <= k8s_configmap_bytes;
  const std::string id = plan.id;
  const std::string results_dir = "/results/" + id;
  const std::string plan_path =
      plan_in_configmap ? "/plan/plan.json" : "/results/plans/" + id + ".json";
  const json labels = {{"app.kubernetes.io/name", "endoswarm"},
                       {"endoswarm/plan", id}};
  const auto with_component = [&](const char* component) {
    auto l = labels;
    l["app.kubernetes.io/component"] = component;
    return l;
  };
  // The image's user (docker/Dockerfile: USER 10001:10001), numeric so that the
  // kubelet can check runAsNonRoot.
  const json pod_security = {{"runAsNonRoot", true},
                             {"runAsUser", 10001},
                             {"runAsGroup", 10001},
                             {"fsGroup", 10001},
                             {"seccompProfile", {{"type", "RuntimeDefault"}}}};
  const json container_security = {{"allowPrivilegeEscalation", false},
                                   {"readOnlyRootFilesystem", true},
                                   {"capabilities", {{"drop", {"ALL"}}}}};
  json volumes = {{{"name", "results"},
                   {"persistentVolumeClaim", {{"claimName", "endoswarm-results"}}}}};
  json mounts = {{{"name", "results"}, {"mountPath", "/results"}}};
  if (plan_in_configmap) {
    volumes.push_back({{"name", "plan"}, {"configMap", {{"name", "endoswarm-plan-" + id}}}});
    mounts.push_back({{"name", "plan"}, {"mountPath", "/plan"}, {"readOnly", true}});
  }
  json command = {"endoswarm", "run", "--plan", plan_path, "--out", results_dir};
  if (tasks < runs) {
    command.push_back("--shard");
    command.push_back("$(TASK_INDEX)/" + std::to_string(tasks));
  } else {
    command.push_back("--index");
    command.push_back("$(TASK_INDEX)");
  }
  json claim = {{"apiVersion", "v1"},
                {"kind", "PersistentVolumeClaim"},
                {"metadata", {{"name", "endoswarm-results"}, {"labels", with_component("storage")}}},
                {"spec",
                 {{"accessModes", {"ReadWriteMany"}},
                  {"resources", {{"requests", {{"storage", "1Gi"}}}}}}}};
  if (!o.k8s_storage_class.empty()) claim["spec"]["storageClassName"] = o.k8s_storage_class;
  const json copier = {
      {"apiVersion", "v1"},
      {"kind", "Pod"},
      {"metadata", {{"name", "endoswarm-results"}, {"labels", with_component("storage")}}},
      {"spec",
       {{"securityContext", pod_security},
        {"containers",
         {{{"name", "shell"},
           {"image", o.k8s_image},
           {"imagePullPolicy", "IfNotPresent"},
           {"command", {"sleep", "infinity"}},
           {"securityContext", container_security},
           {"resources", {{"requests", {{"cpu", "10m"}, {"memory", "16Mi"}}}}},
           {"volumeMounts", {{{"name", "results"}, {"mountPath", "/results"}}}}}}},
        {"volumes", {volumes[0]}}}}};
  const json job = {
      {"apiVersion", "batch/v1"},
      {"kind", "Job"},
      {"metadata", {{"name", "endoswarm-sweep-" + id}, {"labels", with_component("sweep")}}},
      {"spec",
       {{"completionMode", "Indexed"},
        {"completions", tasks},
        {"parallelism", std::min(tasks, o.k8s_parallelism)},
        // Each index is retried on its own; a retried index rewrites its own files.
        {"backoffLimitPerIndex", 3},
        {"maxFailedIndexes", std::max<std::size_t>(1, tasks / 10)},
        // Exit status 2 is bad input (a wrong plan or index): retrying cannot help.
        {"podFailurePolicy",
         {{"rules",
           {{{"action", "FailIndex"},
             {"onExitCodes", {{"containerName", "run"}, {"operator", "In"}, {"values", {2}}}}},
            {{"action", "Ignore"},
             {"onPodConditions", {{{"type", "DisruptionTarget"}, {"status", "True"}}}}}}}}},
        {"template",
         {{"metadata", {{"labels", with_component("sweep")}}},
          {"spec",
           {{"restartPolicy", "Never"},
            {"securityContext", pod_security},
            {"containers",
             {{{"name", "run"},
               {"image", o.k8s_image},
               {"imagePullPolicy", "IfNotPresent"},
               // The image's entrypoint is `endoswarm serve`; a task replaces it.
               {"command", command},
               {"env",
                {{{"name", "TASK_INDEX"},
                  {"valueFrom",
                   {{"fieldRef",
                     {{"fieldPath",
                       "metadata.annotations['batch.kubernetes.io/job-completion-index']"}}}}}}}},
               {"securityContext", container_security},
               {"resources",
                {{"requests", {{"cpu", "1"}, {"memory", "256Mi"}}},
                 {"limits", {{"memory", "1Gi"}}}}},
               {"volumeMounts", mounts}}}},
            {"volumes", volumes}}}}}}}};
  std::string text =
      "# endoswarm plan " + id + " (" + std::to_string(runs) + " runs) as a Kubernetes Indexed "
      "Job of " + std::to_string(tasks) + (tasks < runs ? " shards" : " runs") +
      ", written by `endoswarm plan --k8s-job`.\n"
      "# Results go to " + results_dir + " on the volume endoswarm-results; the plan " +
      (plan_in_configmap ? "is the ConfigMap endoswarm-plan-" + id + " (mounted at /plan)"
                         : "is too large for a ConfigMap: copy it to " + plan_path +
                               " on the volume first") +
      ".\n# docs/cluster.md (\"Kubernetes\") walks through applying it and collecting.\n";
  const auto document = [&text](const json& object) { text += "---\n" + object.dump(2) + "\n"; };
  if (plan_in_configmap)
    document({{"apiVersion", "v1"},
              {"kind", "ConfigMap"},
              {"metadata", {{"name", "endoswarm-plan-" + id}, {"labels", with_component("plan")}}},
              {"data", {{"plan.json", plan_text}}}});
  document(claim);
  document(copier);
  document(job);
  return text;
}

Plan plan_from_flags(const PlanOptions& o) {
  Plan plan;
  plan.spec = spec_from_flags(o.experiment, "plan");
  plan.scenario_document = sim::scenario_document(*plan.spec.scenario_model);
  plan.params_document = controller::params_document(*plan.spec.params_model);
  return plan;
}

// The experiment request is read by the one reader of experiments
// (sim::from_json), held to the limits of a plan (sim::Limits).
Plan plan_from_experiment(const std::string& path) {
  const auto body = sim::read_json_file(path, "--experiment");
  Plan plan;
  try {
    plan.spec = sim::from_json(body);
  } catch (const ValidationError& e) {
    throw ValidationError("experiment file " + path, e.problems());
  }
  auto& spec = plan.spec;
  plan.scenario_document = sim::scenario_document(*spec.scenario_model);
  plan.params_document = spec.params_model ? controller::params_document(*spec.params_model)
                                           : controller::default_params_json();
  // A plan holds the whole parameter document and no priority.
  spec.params = nullptr;
  spec.priority = 0;
  return plan;
}

}  // namespace

void add_plan_command(CLI::App& app, Context& context) {
  auto o = std::make_shared<PlanOptions>();
  CLI::App* cmd = app.add_subcommand(
      "plan", "Expand a sweep into a self-contained plan file for a cluster job array");
  auto* experiment =
      cmd->add_option("--experiment", o->experiment_file,
                      "JSON file with the body of POST /api/experiments (instead of the flags)");
  auto& e = o->experiment;
  auto* scenario = cmd->add_option("--scenario", e.scenario, "Built-in scenario or a .json file");
  scenario->excludes(experiment);
  auto flags = add_experiment_flags(*cmd, e);
  flags.push_back(add_params_flag(*cmd, e));
  flags.push_back(cmd->add_option("--name", e.name, "Name of the experiment"));
  flags.push_back(cmd->add_option("--trace-interval", e.trace_interval_s,
                                  "Trace interval for `run --plan --trace`, seconds (0: 0.1)"));
  for (auto* flag : flags) flag->excludes(experiment);
  cmd->add_option("--out", o->out, "Plan file to write")->required();
  cmd->add_option("--k8s-job", o->k8s_job,
                  "Also write the Kubernetes manifests (plan ConfigMap, results volume, "
                  "Indexed Job) to this file");
  cmd->add_option("--k8s-tasks", o->k8s_tasks,
                  "With --k8s-job: the Job's completions; fewer than the runs shards them "
                  "(default: the runs, at most 1000)");
  cmd->add_option("--k8s-parallelism", o->k8s_parallelism, "With --k8s-job: pods at once")
      ->capture_default_str();
  cmd->add_option("--k8s-image", o->k8s_image, "With --k8s-job: the endoswarm image")
      ->capture_default_str();
  cmd->add_option("--k8s-storage-class", o->k8s_storage_class,
                  "With --k8s-job: the results volume's storage class (ReadWriteMany; "
                  "default: the cluster's default class)");
  cmd->callback([o, &context] {
    if (o->experiment_file.empty() && o->experiment.scenario.empty())
      throw UsageError("plan: give --scenario (with the sweep's flags) or --experiment FILE");
    {
      const std::filesystem::path out(o->out);
      std::error_code ec;
      if (std::filesystem::is_directory(out, ec))
        throw UsageError("--out: '" + o->out + "' is a directory; give the plan file's name");
      const auto parent =
          out.parent_path().empty() ? std::filesystem::path(".") : out.parent_path();
      if (!std::filesystem::is_directory(parent, ec))
        throw UsageError("--out: the directory of '" + o->out + "' does not exist");
    }
    Plan plan =
        o->experiment_file.empty() ? plan_from_flags(*o) : plan_from_experiment(o->experiment_file);
    finish_plan(plan,
                o->experiment_file.empty() ? "plan" : "experiment file " + o->experiment_file);
    const auto text = plan_json(plan).dump() + "\n";
    // Checked before anything is written.
    const auto manifests = o->k8s_job.empty() ? std::string() : k8s_manifests(plan, text, *o);
    write_file_atomically(o->out, "--out", [&](std::ostream& out) { out << text; });
    if (!o->k8s_job.empty())
      write_file_atomically(o->k8s_job, "--k8s-job", [&](std::ostream& out) { out << manifests; });
    std::cout << plan.runs.size() << " runs (" << plan.spec.robot_counts.size()
              << " robot counts x " << plan.spec.runs_per_count << "), plan " << plan.id
              << ", written to " << o->out << "\n";
    context.exit_code = exit_ok;
  });
}

}  // namespace endoswarm::cli
