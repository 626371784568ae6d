# The stages of one scene's pipeline, shared by pipelines/*/rules.mk.
# One pipeline per scene: $(1) scene name, $(2) scenario file.
define pipeline
$(BUILD)/$(1)/blocks.json: $(2) $(BIN)/voronoi-gen
	@mkdir -p $$(@D)
	$(BIN)/voronoi-gen $(2) -o $$@ $(QUIET)
$(BUILD)/$(1)/mesh.msh: $(2) $(BIN)/dvib-mesh
	@mkdir -p $$(@D)
	$(BIN)/dvib-mesh $(2) -o $$@ $(QUIET)
$(BUILD)/$(1)/model.msh: $(2) $(BUILD)/$(1)/mesh.msh $(BUILD)/$(1)/blocks.json $(BUILD)/$(1)/format $(BIN)/classify-bonds
	$(BIN)/classify-bonds $(2) $(BUILD)/$(1)/mesh.msh $(BUILD)/$(1)/blocks.json --format $(FORMAT) -o $$@ $(QUIET)
# The scene's FORMAT, rewritten only when it changes, so that a new one remakes model.msh and
# everything after it.
$(BUILD)/$(1)/format: FORCE
	@mkdir -p $$(@D)
	@echo $(FORMAT) | cmp -s - $$@ || echo $(FORMAT) > $$@
$(BUILD)/$(1)/model.png: $(2) $(BUILD)/$(1)/model.msh $(BUILD)/$(1)/blocks.json $(BIN)/plot-model
	$(BIN)/plot-model $(2) $(BUILD)/$(1)/model.msh $(BUILD)/$(1)/blocks.json -o $$@ $(QUIET)
$(1): deps $(BUILD)/$(1)/model.msh $(BUILD)/$(1)/model.png
endef


# The explicit stage of a scene without a static stage: $(1) scene name, $(2) scenario file.
define dynamic
$(BUILD)/$(1)/dynamic.msh: $(2) $(BUILD)/$(1)/model.msh $(BIN)/solve-dynamic
	$(BIN)/solve-dynamic $(2) $(BUILD)/$(1)/model.msh --format $(FORMAT) -o $$@ $(QUIET)
$(1): $(BUILD)/$(1)/dynamic.msh
endef

# The fragment report of a scene's last frame: $(1) scene name, $(2) scenario file.
define report
$(BUILD)/$(1)/report.json: $(2) $(BUILD)/$(1)/model.msh $(BUILD)/$(1)/dynamic.msh $(BUILD)/$(1)/blocks.json $(BIN)/fragment-report
	$(BIN)/fragment-report $(2) $(BUILD)/$(1)/model.msh $(BUILD)/$(1)/dynamic.msh $(BUILD)/$(1)/blocks.json -o $$@ $(QUIET)
$(1): $(BUILD)/$(1)/report.json
endef

# ParaView: the frames of a scene's dynamic.msh as VTU files and a .pvd series (meshio).
define vtu
$(BUILD)/$(1)/vtu/frames.pvd: $(BUILD)/$(1)/dynamic.msh scripts/msh_to_vtu.py
	/usr/bin/python3 scripts/msh_to_vtu.py $$< $(BUILD)/$(1)/vtu
$(1)-vtu: deps $(BUILD)/$(1)/vtu/frames.pvd
.PHONY: $(1)-vtu
endef

# The implicit static stage (in-situ stress and gravity): $(1) scene name, $(2) scenario file.
define static
$(BUILD)/$(1)/static.msh: $(2) $(BUILD)/$(1)/model.msh $(BIN)/solve-static
	$(BIN)/solve-static $(2) $(BUILD)/$(1)/model.msh --format $(FORMAT) -o $$@ $(QUIET)
$(1): $(BUILD)/$(1)/static.msh
endef

# The explicit stage started from the static state, after the excavation: $(1) scene, $(2) scenario.
define dynamic_after_static
$(BUILD)/$(1)/dynamic.msh: $(2) $(BUILD)/$(1)/model.msh $(BUILD)/$(1)/static.msh $(BIN)/solve-dynamic
	$(BIN)/solve-dynamic $(2) $(BUILD)/$(1)/model.msh --initial $(BUILD)/$(1)/static.msh --format $(FORMAT) -o $$@ $(QUIET)
$(1): $(BUILD)/$(1)/dynamic.msh
endef
