# Paper example 2: roadway excavation in a layered, blocky rock mass, and its elastic twin
# (every intra-block bond linear elastic, the paper's Fig. 9). The static stage applies the
# in-situ stresses and gravity; the dynamic stage removes the excavation and runs the collapse.
TUNNEL_SCENES := tunnel tunnel-elastic
$(foreach s,$(TUNNEL_SCENES),$(eval $(call pipeline,$(s),pipelines/tunnel/$(s).json)))
$(foreach s,$(TUNNEL_SCENES),$(eval $(call static,$(s),pipelines/tunnel/$(s).json)))
$(foreach s,$(TUNNEL_SCENES),$(eval $(call dynamic_after_static,$(s),pipelines/tunnel/$(s).json)))
$(foreach s,$(TUNNEL_SCENES),$(eval $(call report,$(s),pipelines/tunnel/$(s).json)))
$(foreach s,$(TUNNEL_SCENES),$(eval $(call vtu,$(s))))
.PHONY: $(TUNNEL_SCENES)
