"""Many-platelet assembly protocols on ``fix rigid/small``: build, settle, compress, shear, nve."""
