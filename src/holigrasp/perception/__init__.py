"""Perception: depth to point clouds, support-plane removal, object segmentation."""
