"""Compatibility layers: ``froxel.compat.pyrender`` renders pyrender scripts with froxel."""
