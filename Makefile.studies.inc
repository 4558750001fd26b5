# Study targets of the make front door (included by Makefile.studies; docs/ENSEMBLE.md).
#
#   make -f Makefile.studies study STUDY=studies/X.json -j2   run what is missing (one make target per realization)
#   make -f Makefile.studies study-status STUDY=...           done / running / failed / missing, time left
#   make -f Makefile.studies study-plan STUDY=...             list the realizations
#   make -f Makefile.studies study-run STUDY=... JOBS=2       the same through the local process pool
#   make -f Makefile.studies study-mpi STUDY=... NP=3         the same through MPI (rank 0 manages)
#   make -f Makefile.studies study-slurm STUDY=...            write a Slurm job-array script
#
# Variables: STUDY (spec), RESULTS (results root, default results), RETRY=1 (also rerun failed
# realizations), RISER (the riser executable, default $(BUILD_DIR)/bin/riser), THREADS (threads
# inside each realization, default 1; results do not depend on it: -jJ THREADS=T uses J x T cores,
# for a study with fewer realizations than cores).
# A failed realization makes `study` exit non-zero after the others ran (-k); it is recorded in
# RESULTS/<name>/runs/<id>.json and retried only with RETRY=1.

BUILD_DIR ?= build
RISER ?= $(BUILD_DIR)/bin/riser
STUDY ?= studies/demo.json
RESULTS ?= results
JOBS ?= 2
NP ?= 3
THREADS ?= 1
RETRY ?=
MPIRUN ?= mpirun
MPIRUN_FLAGS ?= --oversubscribe $(if $(filter 0,$(shell id -u 2>/dev/null)),--allow-run-as-root)

_study_riser = $(abspath $(RISER))
_study_retry = $(if $(RETRY),--retry-failed)
_study_check = @test -x $(_study_riser) || { echo "$(RISER) is not built (cmake -S . -B $(BUILD_DIR) && cmake --build $(BUILD_DIR))" >&2; exit 2; }

.PHONY: study study-status study-plan study-run study-mpi study-slurm

# Regenerates RESULTS/<name>/Makefile.generated from the spec (cheap), then lets make decide
# what is missing. The sub-make shares this make's job slots (-jN).
study:
	$(_study_check)
	@mf=$$($(_study_riser) study makefile $(STUDY) --results $(RESULTS)) || exit $$?; \
	  $(MAKE) --no-print-directory -k -f "$$mf" RISER=$(_study_riser) JOBS=$(JOBS) THREADS=$(THREADS) STUDY_FLAGS="$(_study_retry)" all; rc=$$?; \
	  $(_study_riser) study status $(STUDY) --results $(RESULTS) | head -n 2; exit $$rc

study-status:
	$(_study_check)
	@$(_study_riser) study status $(STUDY) --results $(RESULTS) --jobs $(JOBS)

study-plan:
	$(_study_check)
	@$(_study_riser) study plan $(STUDY) --results $(RESULTS)

study-run:
	$(_study_check)
	$(_study_riser) study run $(STUDY) --results $(RESULTS) --jobs $(JOBS) --threads $(THREADS) $(_study_retry)

study-mpi:
	$(_study_check)
	$(MPIRUN) $(MPIRUN_FLAGS) -np $(NP) $(_study_riser) study run $(STUDY) --results $(RESULTS) --mpi $(_study_retry)

study-slurm:
	$(_study_check)
	@$(_study_riser) study slurm $(STUDY) --results $(RESULTS) --threads $(THREADS)
