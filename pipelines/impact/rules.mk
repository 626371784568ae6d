# Paper example 1 at its 25 m/s, at 100 m/s where blocks get smashed, and their elastic twins
# (the target's intra-block bonds linear elastic, the paper's Fig. 6).
IMPACT_SCENES := impact impact-fast impact-elastic impact-fast-elastic impact-soft impact-fast-soft
$(foreach s,$(IMPACT_SCENES),$(eval $(call pipeline,$(s),pipelines/impact/$(s).json)))
$(foreach s,$(IMPACT_SCENES),$(eval $(call dynamic,$(s),pipelines/impact/$(s).json)))
$(foreach s,$(IMPACT_SCENES),$(eval $(call report,$(s),pipelines/impact/$(s).json)))
$(foreach s,$(IMPACT_SCENES),$(eval $(call vtu,$(s))))
.PHONY: $(IMPACT_SCENES)
