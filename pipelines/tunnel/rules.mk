# Paper example 2: roadway excavation in a layered, blocky rock mass. For now the pipeline
# runs the geometry stages and the static stage (in-situ stress and gravity); the excavation
# and the collapse (solve-dynamic --initial static.msh) are not built yet.
$(eval $(call pipeline,tunnel,pipelines/tunnel/tunnel.json))
$(eval $(call static,tunnel,pipelines/tunnel/tunnel.json))
.PHONY: tunnel
