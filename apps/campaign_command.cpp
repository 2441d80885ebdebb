// bondlab campaign — a table of biaxial tests (axes: any configuration key and R_tb; by default the
// paper's sigma3 x R_tb) with their collected results: campaign.csv, envelopes.csv, campaign.h5,
// trends.json and figures (docs/campaign.md). Local (--jobs N), under `mpirun -n K` (a dynamic
// queue of runs over the ranks) or one run per job of a job array (--only INDEX). The campaign
// itself is the campaign library's (bondlab/campaign/campaign.hpp); this file parses and reports.
#include <iostream>
#include <memory>

#include "bondlab/campaign/campaign.hpp"
#include "command.hpp"

namespace bondlab::app {
namespace {

int exit_code(const campaign::CampaignOutcome& outcome) {
  using campaign::CampaignStatus;
  switch (outcome.status) {
    case CampaignStatus::complete:
    case CampaignStatus::only_run_done:
    case CampaignStatus::worker_done: return kExitOk;
    case CampaignStatus::runs_failed:
      std::cerr << "bondlab campaign: " << outcome.failed << " of " << outcome.runs
                << " runs failed (see above and runs/<name>/campaign_run.json); the collected files hold the "
                   "others\n";
      return kExitFailure;
    case CampaignStatus::only_run_failed: return kExitFailure;
    case CampaignStatus::stopped: return kExitBadInput;  // another rank reported the bad input
  }
  return kExitFailure;
}

void add_run_options(CLI::App* app, campaign::CampaignOptions& o) {
  app->add_option("--set", o.overrides, "override a configuration value of every run: section.key=value");
  app->add_option("--jobs", o.jobs, "runs at once in this process (default 1)");
  app->add_option(
      "--threads-per-run", o.threads_per_run,
      "OpenMP threads of each run (default: 1 with --jobs > 1 or under MPI, else the OpenMP default)");
  app->add_flag("--resume", o.resume, "continue a campaign in --out (the default when it holds one)");
  app->add_option("--only", o.only,
                  "run only the run with this index (0-based; for job arrays), collect nothing");
  app->add_flag("!--no-plots", o.plots, "do not draw PNG figures");
  app->add_flag("!--no-progress", o.progress, "no progress display");
  app->add_option("--kill-at-step", o.kill_at_step, "testing aid: the process kills itself after this step")
      ->group("");
  app->add_option("--kill-run", o.kill_run, "testing aid: ... in this run only")->group("");
  app->add_option("--kill-rank", o.kill_rank, "testing aid: ... on this MPI rank only")->group("");
  app->add_option("--kill-signal", o.kill_signal, "testing aid: ... with this signal (default 9)")->group("");
  app->add_option("--rank-timeout", o.rank_timeout,
                  "MPI: seconds without word from a rank before its run is reported lost (default 60)")
      ->check(CLI::PositiveNumber);
}

Command make_campaign_command(CLI::App& parent) {
  auto o = std::make_shared<campaign::CampaignOptions>();
  auto* app = parent.add_subcommand("campaign",
                                    "A campaign of biaxial tests (default: the paper's sigma3 x R_tb) "
                                    "with envelopes, trends and figures");
  app->add_option("--config", o->config, "campaign file (TOML), e.g. data/dem/paper_campaign.toml")
      ->required()
      ->check(CLI::ExistingFile);
  app->add_option("--out", o->out, "output directory (rerunning into it skips finished runs, resumes others)")
      ->required();
  app->add_option("--law-samples", o->law_samples,
                  "law samples (bondlab-law-samples/1): each runs every test")
      ->check(CLI::ExistingFile);
  app->add_option(
         "--measured", o->measured,
         "laboratory curves (sigma3_Pa, axial_strain, q_Pa, volumetric_strain): overlaid, rmse per segment")
      ->check(CLI::ExistingFile);
  app->add_option("--html", o->html,
                  "write the collected results as one self-contained HTML page (curves, envelopes, trends)");
  add_run_options(app, *o);
  return {app, [o] { return exit_code(campaign::run_campaign(*o, std::cout)); }};
}

const bool registered = register_command(55, make_campaign_command);
}  // namespace
}  // namespace bondlab::app
