"""The plant: flight conditions, wing data, doublet-lattice tables, their rational approximation
and the state-space model (:mod:`.plant`).

:mod:`.geometry` holds the planform and its panel mesh (used at run time); :mod:`.dlm` computes
doublet-lattice forces and is needed only to build aerodynamic tables (:mod:`.aero_tables`).
:mod:`.aerodynamics` holds the classical references (Theodorsen) the model is checked against.
"""
