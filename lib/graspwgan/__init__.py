"""graspwgan: conditional WGAN-GP grasp synthesis for the Shadow Dexterous Hand."""

__version__ = "0.1.0"
