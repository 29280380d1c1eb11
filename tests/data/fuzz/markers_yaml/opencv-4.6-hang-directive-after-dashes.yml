%YAML:1.0
---%YAML:0
--_-
mr