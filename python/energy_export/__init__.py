"""The grasp energy model: torch definition, training, export to the C++ runtime's weights file, evaluation."""
