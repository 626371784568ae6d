# Laboratory tests of a rock model (docs/lab.md): a direct tension bar, a notched strip, a
# Brazilian disc and a compressed prism, each driven by a velocity boundary; lab-report reads strength, Young's modulus,
# the fracture energy, the indirect tensile strength and the UCS off the named boundaries' history.
LAB_SCENES := tension notch brazilian ucs
$(foreach s,$(LAB_SCENES),$(eval $(call pipeline,$(s),pipelines/lab/$(s).json)))
$(foreach s,$(LAB_SCENES),$(eval $(call dynamic,$(s),pipelines/lab/$(s).json)))
$(BUILD)/tension/lab.json: pipelines/lab/tension.json $(BUILD)/tension/dynamic.msh $(BIN)/lab-report
	$(BIN)/lab-report tension pipelines/lab/tension.json $(BUILD)/tension/dynamic.json -o $@ $(QUIET)
$(BUILD)/notch/lab.json: pipelines/lab/notch.json $(BUILD)/notch/dynamic.msh $(BIN)/lab-report
	$(BIN)/lab-report notch pipelines/lab/notch.json $(BUILD)/notch/dynamic.json --ligament 0.02 -o $@ $(QUIET)
$(BUILD)/brazilian/lab.json: pipelines/lab/brazilian.json $(BUILD)/brazilian/dynamic.msh $(BIN)/lab-report
	$(BIN)/lab-report brazilian pipelines/lab/brazilian.json $(BUILD)/brazilian/dynamic.json -o $@ $(QUIET)
# How the disc split: its pieces (it has no Voronoi blocks, so they are counted with --include-unblocked).
$(BUILD)/brazilian/report.json: pipelines/lab/brazilian.json $(BUILD)/brazilian/model.msh $(BUILD)/brazilian/dynamic.msh $(BUILD)/brazilian/blocks.json $(BIN)/fragment-report
	$(BIN)/fragment-report pipelines/lab/brazilian.json $(BUILD)/brazilian/model.msh $(BUILD)/brazilian/dynamic.msh $(BUILD)/brazilian/blocks.json --include-unblocked -o $@ $(QUIET)
$(BUILD)/ucs/lab.json: pipelines/lab/ucs.json $(BUILD)/ucs/dynamic.msh $(BIN)/lab-report
	$(BIN)/lab-report ucs pipelines/lab/ucs.json $(BUILD)/ucs/dynamic.json -o $@ $(QUIET)
tension: $(BUILD)/tension/lab.json
notch: $(BUILD)/notch/lab.json
brazilian: $(BUILD)/brazilian/lab.json $(BUILD)/brazilian/report.json
ucs: $(BUILD)/ucs/lab.json
.PHONY: $(LAB_SCENES)

# Dynamic fragmentation of a bar (docs/lab.md): the bar of pipelines/lab/bar-fragmentation.json stretched
# uniformly at several rates, its mean fragment length against Grady's energy-balance size.
BAR_RATES ?= 100,300,1000,3000
bar-fragmentation: deps $(BIN)/lab-fragmentation $(addprefix $(BIN)/,$(STAGES))
	@mkdir -p $(BUILD)/bar-fragmentation
	$(BIN)/lab-fragmentation pipelines/lab/bar-fragmentation.json --rates $(BAR_RATES) -o $(BUILD)/bar-fragmentation/bar.json $(QUIET)
.PHONY: bar-fragmentation


# The softening law's inputs that reproduce a rock's laboratory E, tensile strength and fracture
# energy (docs/lab.md, "Calibration"): rounds of the tension bar and the notched strip.
CALIBRATE_TARGETS ?= pipelines/lab/targets/sandstone.json
calibrate: deps $(BIN)/lab-calibrate $(BIN)/lab-report $(addprefix $(BIN)/,$(STAGES))
	@mkdir -p $(BUILD)/calibrate
	$(BIN)/lab-calibrate $(CALIBRATE_TARGETS) -o $(BUILD)/calibrate/materials.json $(QUIET)
.PHONY: calibrate
