"""The term passes: one AOV per GL term (ambient, diffuse, specular, emission), written by the
material and added to every view layer while the look is applied (``aovs``)."""
