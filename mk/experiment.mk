# commap-experiment (tools/commap-experiment): grids of commap-sim missions, run locally through
# GNU parallel or on Slurm, reported with the seed's figures and ANOVA (tools/README.md).
#   make experiment        the seed grid (section IV: Office and Cluttered x 2, 4, 6 robots x PM,
#                          RM, RAND x 5 runs x 30 min, and the robustness rows at 4 robots with
#                          PM), the seed's constant-mean GPs: 120 missions; then the realistic
#                          rows (grids/pm-rand-realistic.toml: PM against RAND on the realistic
#                          signal with commap's default map-aware mean, office and cluttered x 4
#                          and 6 robots x 5 runs): 40 missions; then, when ../shared/maps is
#                          there, the same on its two real maps (grids/pm-rand-real-maps.toml):
#                          40 missions. About 40 minutes on 2 cores (a 6-robot mission is under
#                          a minute of CPU); resumable (run it again and it goes on where it
#                          stopped). The reports are the checked-in ones:
#                          tools/commap-experiment/seed-report/, realistic-report/ and
#                          real-maps-report/.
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

# Each report is written even when some missions failed (it lists them); the target still fails then.
EXPERIMENT_REPORTS ?= tools/commap-experiment
# The real maps the real-maps grid names (its envs are paths under this folder).
REAL_MAPS := ../shared/maps
experiment: $(BUILD)/.deps $(EXPERIMENT_BINS)
	@echo "make experiment: the seed grid (120 missions of 30 simulated minutes), then the realistic rows (40)"
	@echo "  and the real maps of $(REAL_MAPS) (40, when it is there), $(EXPERIMENT_JOBS) at once:"
	@echo "  about 40 minutes on a 2-core machine (a mission takes 5-40 s of CPU);"
	@echo "  progress and an ETA follow. Interrupt it at any time: make experiment again skips the missions that finished."
	$(BUILD)/commap-experiment plan --grid seed -o $(EXPERIMENT_OUT)/jobs.txt
	$(BUILD)/commap-experiment plan --grid tools/commap-experiment/grids/pm-rand-realistic.toml -o $(EXPERIMENT_OUT)-realistic/jobs.txt
	@rc=0; $(BUILD)/commap-experiment run $(EXPERIMENT_OUT)/jobs.txt --jobs $(EXPERIMENT_JOBS) || rc=$$?; \
	  $(BUILD)/commap-experiment report $(EXPERIMENT_OUT) -o $(EXPERIMENT_REPORTS)/seed-report || rc=1; \
	  $(BUILD)/commap-experiment run $(EXPERIMENT_OUT)-realistic/jobs.txt --jobs $(EXPERIMENT_JOBS) || rc=$$?; \
	  $(BUILD)/commap-experiment report $(EXPERIMENT_OUT)-realistic -o $(EXPERIMENT_REPORTS)/realistic-report || rc=1; \
	  if [ -f $(REAL_MAPS)/willow-full.yaml ] && [ -f $(REAL_MAPS)/grass.yaml ]; then \
	    $(BUILD)/commap-experiment plan --grid tools/commap-experiment/grids/pm-rand-real-maps.toml -o $(EXPERIMENT_OUT)-real-maps/jobs.txt && \
	    { $(BUILD)/commap-experiment run $(EXPERIMENT_OUT)-real-maps/jobs.txt --jobs $(EXPERIMENT_JOBS) || rc=$$?; } && \
	    $(BUILD)/commap-experiment report $(EXPERIMENT_OUT)-real-maps -o $(EXPERIMENT_REPORTS)/real-maps-report || rc=1; \
	  else echo "make experiment: $(REAL_MAPS) is not there: the real-maps grid is skipped"; fi; \
	  echo "make experiment: reports in $(EXPERIMENT_REPORTS)/seed-report, realistic-report and real-maps-report (report.md)"; \
	  exit $$rc

experiment-small: $(BUILD)/.deps $(EXPERIMENT_BINS)
	$(BUILD)/commap-experiment plan --grid small -o $(EXPERIMENT_SMALL_OUT)/jobs.txt
	$(BUILD)/commap-experiment run $(EXPERIMENT_SMALL_OUT)/jobs.txt --jobs $(EXPERIMENT_JOBS)
	$(BUILD)/commap-experiment report $(EXPERIMENT_SMALL_OUT) -o $(EXPERIMENT_SMALL_OUT)/report
	@echo "make experiment-small: report in $(EXPERIMENT_SMALL_OUT)/report/report.md"

slurm-check: $(BUILD)/.deps $(EXPERIMENT_BINS)
	@sh mk/deps.sh slurm-wlm munge
	sh mk/slurm_check.sh $(BUILD) out/slurm-check
