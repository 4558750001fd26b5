# The paper's studies (docs/RESULTS.md), included by Makefile.studies. Each target runs what is
# missing of its study through the make front door (an interrupted run continues where it
# stopped), analyses it and copies the report (md, json, csv, png; never HDF5) to docs/results/.
#
#   make -f Makefile.studies paper -j2          every paper study and its report
#   make -f Makefile.studies fig4 -j2           one study (fig4, fig5, fig6, regime-map, convergence-uc)
#   make -f Makefile.studies uncertain-riser -j2  beyond the paper, not in `paper`: the paper riser
#                                               with five uncertain inputs (336 runs, about 9 core-hours)
#   make -f Makefile.studies publish STUDY=...  analyse a study and copy its report to docs/results/

PAPER_STUDIES = fig4_velocity fig5_wide fig6_restitution_friction regime_map convergence_uc
DOCS_RESULTS ?= docs/results

.PHONY: paper fig4 fig5 fig6 regime-map convergence-uc uncertain-riser publish

# Analyse and copy one study's report (STUDY=studies/<name>.json). A report.json over 1 MiB (a
# study of many input samples) stays in the results folder: git keeps no large files, and the CSV
# tables carry its per-point, per-realization and uncertain-input rows.
publish: | build-riser
	$(_study_check)
	$(_study_riser) analyze $(STUDY) --results $(RESULTS)
	@name=$$(basename $(STUDY) .json); src=$(RESULTS)/$$name/report; dst=$(DOCS_RESULTS)/$$name; \
	  mkdir -p $$dst && rm -f $$dst/*.png $$dst/report.json $$dst/report.html && \
	  cp $$src/report.md $$src/report.html $$src/*.csv $$dst/ && cp $$src/*.png $$dst/ 2>/dev/null; \
	  if [ $$(stat -c %s $$src/report.json) -le 1048576 ]; then cp $$src/report.json $$dst/; \
	  else echo "publish: report.json is over 1 MiB: kept in $$src only (the CSV tables beside the report hold its rows)"; fi; \
	  echo "published: $$dst"

define paper_study
$(1): | build-riser
	-$$(MAKE) -f Makefile.studies --no-print-directory study STUDY=studies/$(2).json
	$$(MAKE) -f Makefile.studies --no-print-directory publish STUDY=studies/$(2).json
endef
$(eval $(call paper_study,fig4,fig4_velocity))
$(eval $(call paper_study,fig5,fig5_wide))
$(eval $(call paper_study,fig6,fig6_restitution_friction))
$(eval $(call paper_study,regime-map,regime_map))
$(eval $(call paper_study,convergence-uc,convergence_uc))
$(eval $(call paper_study,uncertain-riser,uncertain_riser))

paper: fig4 fig5 fig6 regime-map convergence-uc
