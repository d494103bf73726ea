# The myxo executable: placeholder until implemented.
