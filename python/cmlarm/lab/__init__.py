"""The lab: what evaluates cmlarm rather than what moves an arm. Experiments (:mod:`.experiments`), the
paper's Sec. IV regenerated (:mod:`.reproduce`, :mod:`.figures`), cmlarm against IK solvers
(:mod:`.compare`), their plots (:mod:`.plots`), the one module of target draws (:mod:`.targets`) and the
report folders (:mod:`._output`). The lab calls the library; the library never imports the lab.
"""
