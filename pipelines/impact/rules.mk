# Paper example 1 at its 25 m/s, and at 100 m/s where blocks get smashed.
$(eval $(call pipeline,impact,pipelines/impact/impact.json))
$(eval $(call pipeline,impact-fast,pipelines/impact/impact-fast.json))
