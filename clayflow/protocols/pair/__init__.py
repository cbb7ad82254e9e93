"""Two-platelet protocols: approach (static scans and dynamic drives), shear, two spheres."""
