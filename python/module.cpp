// The `fras` Python module (fras._fras; python/fras/__init__.py re-exports it): whole episodes and
// campaigns as `fras run --json` / `fras campaign --json` give them, and the Gym-style
// RetractionEnv (retraction_env.cpp). It wraps the C++ library; every computation is fras's own.

#include "convert.hpp"
#include "core/errors.hpp"
#include "experiments/campaign.hpp"
#include "framework/episode.hpp"
#include "reasoner/reasoner.hpp"
#include "retraction_env.hpp"

#include <fmt/format.h>
#include <pybind11/pybind11.h>

namespace py = pybind11;

namespace fras::python {
namespace {

py::object run_episode(const std::string& scenario, const py::object& seed, const py::object& config,
                       const py::object& overrides, bool force_curve) {
  const Config effective = load_config(config, overrides);
  framework::EpisodeOptions options;
  options.scenario = framework::parse_scenario(scenario, "scenario");
  options.seed = seed.is_none() ? effective.seed : to_seed(seed, "seed");
  std::string json;
  {
    const py::gil_scoped_release release;
    json = framework::to_json(framework::run_episode(effective, options), force_curve);
  }
  return from_json(json);
}

py::object campaign(const std::string& scenario, int episodes, const py::object& seed0, int jobs,
                    const py::object& config, const py::object& overrides, bool with_episodes) {
  const Config effective = load_config(config, overrides);
  // The campaign's own checks name the CLI's flags; these name the arguments.
  if (episodes < 1) throw InputError(fmt::format("episodes: expected an integer >= 1, got {}", episodes));
  if (jobs < 0) throw InputError(fmt::format("jobs: expected an integer >= 0, got {}", jobs));
  experiments::CampaignSpec spec;
  spec.scenarios = scenario == "all" ? experiments::parse_scenarios(scenario)
                                     : std::vector{framework::parse_scenario(scenario, "scenario")};
  spec.episodes = episodes;
  spec.seed0 = to_seed(seed0, "seed0");
  spec.jobs = jobs;
  std::vector<experiments::ScenarioRun> runs;
  {
    const py::gil_scoped_release release;
    runs = experiments::run_campaign(effective, spec);
  }
  py::object result = from_json(experiments::campaign_json(runs));
  if (with_episodes) {
    py::list scenarios = result["scenarios"];
    for (std::size_t k = 0; k < runs.size(); ++k) {
      py::list episodes_of;
      for (const framework::EpisodeResult& r : runs[k].results)
        episodes_of.append(from_json(framework::to_json(r, true)));
      scenarios[k]["episodes"] = episodes_of;
    }
  }
  return result;
}

}  // namespace
}  // namespace fras::python

PYBIND11_MODULE(_fras, m) {
  using namespace fras::python;
  m.doc() =
      "fras: autonomous tissue retraction (ASP task reasoning, situation awareness, FE tissue "
      "simulation) from Python.";
  m.attr("__version__") = FRAS_VERSION;

  // fras's errors as Python exceptions with the same text. FrasError is the base of all; an
  // InputError (bad config, action, value) is also a ValueError, the others RuntimeErrors.
  const auto make_error = [&m](const char* name, py::object bases, const char* doc) {
    py::object type = py::reinterpret_steal<py::object>(
        PyErr_NewExceptionWithDoc((std::string("fras.") + name).c_str(), doc, bases.ptr(), nullptr));
    m.attr(name) = type;
    return type;
  };
  static py::object fras_error;
  static py::object input_error;
  static py::object simulation_error;
  static py::object not_available_error;
  fras_error = make_error("FrasError", py::reinterpret_borrow<py::object>(PyExc_Exception),
                          "Base of every error fras raises.");
  input_error = make_error("InputError",
                           py::make_tuple(fras_error, py::reinterpret_borrow<py::object>(PyExc_ValueError)),
                           "Bad input (config file or key, override, action, seed): one line naming it and "
                           "what was expected. Also a ValueError.");
  simulation_error = make_error(
      "SimulationError", py::make_tuple(fras_error, py::reinterpret_borrow<py::object>(PyExc_RuntimeError)),
      "The FE simulation could not produce a valid state. Also a RuntimeError.");
  not_available_error = make_error(
      "NotAvailableError", py::make_tuple(fras_error, py::reinterpret_borrow<py::object>(PyExc_RuntimeError)),
      "Something this build of fras does not provide. Also a RuntimeError.");
  py::register_exception_translator([](std::exception_ptr error) {
    try {
      if (error) std::rethrow_exception(error);
    } catch (const fras::InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const fras::SimulationError& e) {
      PyErr_SetString(simulation_error.ptr(), e.what());
    } catch (const fras::NotAvailableError& e) {
      PyErr_SetString(not_available_error.ptr(), e.what());
    } catch (const fras::Error& e) {
      PyErr_SetString(fras_error.ptr(), e.what());
    }
  });

  m.def("run_episode", &run_episode, py::arg("scenario") = "standard", py::arg("seed") = py::none(),
        py::arg("config") = py::none(), py::arg("overrides") = py::none(), py::arg("force_curve") = false,
        R"doc(Runs one whole episode, as `fras run --json` does, and returns its result dict.

scenario: "standard", "ignore_aps" or "nolimit" (§IV-A).
seed: the environment's seed (int >= 0); None = the config's seed.
config: a YAML config path; None = the built-in defaults (equal to configs/robust.yaml).
overrides: {"dotted.key": value} or ["key=value", ...], as `--set`.
force_curve: also return "force_curve", [[lift_mm, tool_force_N], ...] at every pull tick.

Keys: seed, scenario, visible, visibility (|P_v|/|P_close|, 0..1), replans, max_tool_force_N,
plan_ms, ticks, sim_ms_per_tick, wall_s, episode_s (simulated s), end_reason.
The GIL is released while the episode runs. Raises InputError (a ValueError) for bad input.)doc");
  m.def("campaign", &campaign, py::arg("scenario") = "all", py::arg("episodes") = 100, py::arg("seed0") = 1,
        py::arg("jobs") = 0, py::arg("config") = py::none(), py::arg("overrides") = py::none(),
        py::arg("with_episodes") = false,
        R"doc(Runs a campaign, as `fras campaign --json` does, and returns its dict {"scenarios": [...]}.

scenario: "standard", "ignore_aps", "nolimit" or "all" (the three, in that order).
episodes: per scenario; episode k has seed seed0 + k. jobs: threads (0 = all cores).
config, overrides: as run_episode. with_episodes: add each scenario's per-episode results
(run_episode's dicts with force_curve) under "episodes".

Per scenario: scenario, episodes, success_rate (0..1), visibility_mean, visibility_std,
replans_lateral, replans_regrasp, max_force_mean_N, max_force_std_N, max_force_peak_N,
plan_ms_mean, sim_ms_per_tick_mean, wall_s. The GIL is released while it runs.)doc");
  m.def(
      "parse_action", [](const std::string& atom) { return action_dict(fras::parse_action(atom)); },
      py::arg("atom"),
      "An action atom such as \"reach(psm2,b(2,3))\" as the dict RetractionEnv.step takes. Raises "
      "InputError (a ValueError) naming what is wrong.");
  m.def(
      "default_asp_dir", [] { return fras::reasoner::default_asp_dir().string(); },
      "The knowledge base folder the reasoner loads (the environment variable FRAS_ASP_DIR overrides it).");
  bind_retraction_env(m);
}
