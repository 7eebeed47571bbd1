"""Independent reference of the vesicle-ks analyses (issue 12)."""
