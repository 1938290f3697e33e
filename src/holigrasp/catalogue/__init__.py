"""The object catalogue: categories of everyday objects, their parts, materials and labels."""

from holigrasp.catalogue.catalogue import Catalogue, Instance, PartSpec, load_catalogue, sample_instances

__all__ = ["Catalogue", "Instance", "PartSpec", "load_catalogue", "sample_instances"]
