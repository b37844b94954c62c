"""The paper's object categories and their part names, as the issues state
them: the oracle that the generator and the reasoner are both checked against."""

PARTS = {
    "bottle": ["body", "neck", "cap"],
    "knife": ["blade", "handle"],
    "screwdriver": ["shaft", "handle"],
    "pan": ["pan", "handle"],
    "mug": ["body", "handle"],
    "pliers": ["jaws", "handles"],
    "kettle": ["body", "handle", "spout"],
    "basin": ["body", "rim"],
    "keyboard": ["body"],
    "laptop": ["base", "lid"],
    "pot": ["body", "handle_left", "handle_right"],
}
