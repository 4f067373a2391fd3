# commap-experiment (tools/commap-experiment): grids of commap-sim missions, run locally through
# GNU parallel or on Slurm, reported with the seed's figures and ANOVA (tools/README.md).
#   make experiment        the seed grid (section IV: Office and Cluttered x 2, 4, 6 robots x PM,
#                          RM, RAND x 5 runs x 30 min, and the robustness rows at 4 robots with
#                          PM), the seed's constant-mean GPs: 120 missions, about 15 minutes on
#                          2 cores (a 6-robot mission is under a minute of CPU); resumable (run
#                          it again and it goes on where it stopped); the report in report/.
#                          EXPERIMENT_JOBS missions at once.
#   make experiment-small  the small grid (2 robots x PM, RAND x 2 seeds x 5 min): a minute;
#                          report in out/experiment-small/report/
#   make slurm-check       the small grid as a Slurm array on a one-node Slurm started here
#                          (mk/slurm_check.sh; installs slurm-wlm and munge; needs root)
.PHONY: experiment experiment-small slurm-check

EXPERIMENT_OUT  ?= out/experiment
EXPERIMENT_JOBS ?= $(shell nproc 2>/dev/null || echo 2)
EXPERIMENT_SMALL_OUT ?= out/experiment-small
EXPERIMENT_BINS := $(BUILD)/commap-experiment $(BUILD)/commap-sim

# The report is written even when some missions failed (it lists them); the target still fails then.
experiment: $(BUILD)/.deps $(EXPERIMENT_BINS)
	@echo "make experiment: the seed grid (120 missions of 30 simulated minutes), $(EXPERIMENT_JOBS) at once:"
	@echo "  about 15 minutes on a 2-core machine (a mission takes 5-40 s of CPU); progress and an ETA follow."
	@echo "  Interrupt it at any time: make experiment again skips the missions that finished."
	$(BUILD)/commap-experiment plan --grid seed -o $(EXPERIMENT_OUT)/jobs.txt
	@rc=0; $(BUILD)/commap-experiment run $(EXPERIMENT_OUT)/jobs.txt --jobs $(EXPERIMENT_JOBS) || rc=$$?; \
	  $(BUILD)/commap-experiment report $(EXPERIMENT_OUT) -o report && echo "make experiment: report in report/report.md"; \
	  exit $$rc

experiment-small: $(BUILD)/.deps $(EXPERIMENT_BINS)
	$(BUILD)/commap-experiment plan --grid small -o $(EXPERIMENT_SMALL_OUT)/jobs.txt
	$(BUILD)/commap-experiment run $(EXPERIMENT_SMALL_OUT)/jobs.txt --jobs $(EXPERIMENT_JOBS)
	$(BUILD)/commap-experiment report $(EXPERIMENT_SMALL_OUT) -o $(EXPERIMENT_SMALL_OUT)/report
	@echo "make experiment-small: report in $(EXPERIMENT_SMALL_OUT)/report/report.md"

slurm-check: $(BUILD)/.deps $(EXPERIMENT_BINS)
	@sh mk/deps.sh slurm-wlm munge
	sh mk/slurm_check.sh $(BUILD) out/slurm-check
