%YAML:1.0
---%YAML:1.0
---
#matri1 T  rows: he camer1.0
--a3n 
