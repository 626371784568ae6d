# Paper example 2: roadway excavation in a layered, blocky rock mass.
$(eval $(call pipeline,tunnel,pipelines/tunnel/tunnel.json))
