# divnav rule-based decomposer lexicon (see docs/language.md).
# Loaded at runtime; every key below is required, unknown keys are an error (catches typos).
# All phrases are matched case-insensitively on whole words; multi-word phrases are allowed.
# Extend it freely: add relations, places, inferred places or demands and re-run `divnav decompose`.
version: 1

# Spatial relation phrases. proximity: true  -> the related target is kept in the query set Q
#                                       false -> it is dropped (paper: "not in", "far from").
# A negation word in front of a relation flips it: "not near" becomes a non-proximity relation,
# "not far from" a proximity one. Longest phrase wins ("in front of" before "in").
relations:
  - {phrase: "on top of", proximity: true}
  - {phrase: "on", proximity: true}
  - {phrase: "onto", proximity: true}
  - {phrase: "upon", proximity: true}
  - {phrase: "in", proximity: true}
  - {phrase: "inside", proximity: true}
  - {phrase: "inside of", proximity: true}
  - {phrase: "within", proximity: true}
  - {phrase: "into", proximity: true}
  - {phrase: "under", proximity: true}
  - {phrase: "underneath", proximity: true}
  - {phrase: "beneath", proximity: true}
  - {phrase: "below", proximity: true}
  - {phrase: "above", proximity: true}
  - {phrase: "over", proximity: true}
  - {phrase: "next to", proximity: true}
  - {phrase: "near", proximity: true}
  - {phrase: "nearby", proximity: true}
  - {phrase: "close to", proximity: true}
  - {phrase: "by", proximity: true}
  - {phrase: "beside", proximity: true}
  - {phrase: "besides", proximity: true}
  - {phrase: "alongside", proximity: true}
  - {phrase: "against", proximity: true}
  - {phrase: "at", proximity: true}
  - {phrase: "behind", proximity: true}
  - {phrase: "in front of", proximity: true}
  - {phrase: "to the left of", proximity: true}
  - {phrase: "to the right of", proximity: true}
  - {phrase: "left of", proximity: true}
  - {phrase: "right of", proximity: true}
  - {phrase: "around", proximity: true}
  - {phrase: "among", proximity: true}
  - {phrase: "between", proximity: true}
  - {phrase: "with", proximity: true}
  - {phrase: "not in", proximity: false}
  - {phrase: "not on", proximity: false}
  - {phrase: "far from", proximity: false}
  - {phrase: "far away from", proximity: false}
  - {phrase: "away from", proximity: false}
  - {phrase: "outside", proximity: false}
  - {phrase: "outside of", proximity: false}
  - {phrase: "without", proximity: false}
  - {phrase: "apart from", proximity: false}

# Words that negate the relation right after them ("the rug that is not near the bed").
negations: ["not", "n't", "isn't", "aren't", "never", "no longer"]

# Leading phrases that ask for a search; removed before parsing. Longest match first, repeatedly
# ("please find me" -> "please" then "find me").
command_prefixes:
  - "please"
  - "can you"
  - "could you"
  - "would you"
  - "find me"
  - "find"
  - "locate"
  - "search for"
  - "look for"
  - "go to"
  - "go find"
  - "navigate to"
  - "take me to"
  - "bring me to"
  - "show me"
  - "where is"
  - "where's"
  - "i am looking for"
  - "i'm looking for"
  - "i want to find"
  - "i need to find"
  - "help me find"
  - "get me"
  - "bring me"
  - "fetch"

# Words removed from target phrases (articles, possessives, quantifiers).
determiners: ["the", "a", "an", "my", "your", "his", "her", "its", "our", "their", "this", "that",
              "these", "those", "some", "any", "me"]

# Words removed at the edges of a target phrase ("the cup that is on the table": "cup").
fillers: ["that", "which", "who", "is", "are", "was", "it's", "located", "placed", "sitting",
          "standing", "lying", "hanging", "kept", "stored", "somewhere", "please", "there", "and",
          "directly", "just", "thing", "object", "it", "but"]

# Attribute words (colour, size, material, state). They stay in the target text ("blue rug" is
# queried as "blue rug") and are also listed separately in the target's `attributes`.
attributes: ["red", "green", "blue", "yellow", "orange", "purple", "pink", "brown", "black", "white",
             "grey", "gray", "golden", "silver", "beige", "dark", "light", "big", "large", "small",
             "little", "tiny", "tall", "short", "long", "round", "square", "wooden", "metal",
             "plastic", "glass", "leather", "striped", "old", "new", "empty", "full", "open",
             "closed", "clean", "dirty", "soft", "potted"]

# Places (rooms and areas). An instruction that names one gets no inferred place.
places: ["bathroom", "kitchen", "bedroom", "living room", "dining room", "office", "study",
         "hallway", "corridor", "garage", "laundry room", "basement", "attic", "balcony", "garden",
         "porch", "lobby", "closet", "pantry", "nursery", "playroom", "stairs",
         "staircase", "entrance", "room", "house"]

# Inferred places (paper: T_inferred), used only for a single-object instruction that names no
# place ("a towel" -> towel, in bathroom). Keys are objects (singular); a plural is found by
# stripping a trailing "s"/"es".
inferred_places:
  towel: "bathroom"
  toothbrush: "bathroom"
  toilet paper: "bathroom"
  soap: "bathroom"
  shampoo: "bathroom"
  bathtub: "bathroom"
  shower: "bathroom"
  sink: "bathroom"
  mirror: "bathroom"
  refrigerator: "kitchen"
  fridge: "kitchen"
  microwave: "kitchen"
  oven: "kitchen"
  stove: "kitchen"
  toaster: "kitchen"
  kettle: "kitchen"
  dishwasher: "kitchen"
  pan: "kitchen"
  pot: "kitchen"
  knife: "kitchen"
  fork: "kitchen"
  spoon: "kitchen"
  mug: "kitchen"
  cup: "kitchen"
  plate: "kitchen"
  bowl: "kitchen"
  bed: "bedroom"
  pillow: "bedroom"
  wardrobe: "bedroom"
  dresser: "bedroom"
  nightstand: "bedroom"
  alarm clock: "bedroom"
  sofa: "living room"
  couch: "living room"
  tv: "living room"
  television: "living room"
  remote: "living room"
  armchair: "living room"
  fireplace: "living room"
  laptop: "office"
  monitor: "office"
  keyboard: "office"
  printer: "office"
  desk: "office"
  washing machine: "laundry room"
  dryer: "laundry room"
  car: "garage"
  bicycle: "garage"
  dining table: "dining room"

# Demands (paper: T_impl): an instruction that states a need, not an object. When a trigger
# phrase occurs, `object` becomes the primary target (kind "implied"); the trigger's words are not
# parsed as targets. Longest trigger wins.
demands:
  - {triggers: ["on fire", "there is a fire", "burning"], object: "fire extinguisher"}
  - {triggers: ["dry my hands", "dry my face", "wet hands", "dry myself", "hands are wet",
                "something to dry"], object: "towel"}
  - {triggers: ["wash my hands", "wash my face"], object: "sink"}
  - {triggers: ["greasy", "lather", "scrub"], object: "soap"}
  - {triggers: ["thirsty", "something to drink"], object: "water bottle"}
  - {triggers: ["hot drink", "cup of tea", "some tea", "some coffee"], object: "cup"}
  - {triggers: ["hungry", "something to eat", "a snack"], object: "refrigerator"}
  - {triggers: ["piece of fruit", "some fruit", "a healthy snack"], object: "apple"}
  - {triggers: ["i am cold", "i'm cold", "freezing"], object: "blanket"}
  - {triggers: ["tired", "sleepy", "lie down", "take a nap", "some sleep"], object: "bed"}
  - {triggers: ["sit down", "take a seat", "rest my legs"], object: "chair"}
  - {triggers: ["too dark", "can't see", "cannot see", "more light"], object: "lamp"}
  - {triggers: ["brush my teeth", "teeth need brushing", "clean my teeth"], object: "toothbrush"}
  - {triggers: ["watch tv", "watch television", "watch the news"], object: "television"}
  - {triggers: ["something on tv", "tv channel", "change the channel", "too loud"],
     object: "remote"}
  - {triggers: ["read a story", "something to read", "reading a novel", "read a book"],
     object: "book"}
  - {triggers: ["answer an email", "check my emails", "write a report"], object: "laptop"}
  - {triggers: ["raining", "pouring", "dry in the rain"], object: "umbrella"}
  - {triggers: ["something to cuddle", "soft toy", "cuddly toy"], object: "teddy bear"}
  - {triggers: ["throw away", "rubbish", "garbage"], object: "trash can"}
  - {triggers: ["call my", "text a friend", "make a call"], object: "phone"}
  - {triggers: ["spilled", "mess on the floor"], object: "paper towel"}
  - {triggers: ["write something down", "take notes", "write a note"], object: "pen"}
  - {triggers: ["plants need water", "water the plants"], object: "watering can"}
  - {triggers: ["bleeding", "cut myself", "hurt myself"], object: "first aid kit"}
  - {triggers: ["what time is it"], object: "clock"}
  - {triggers: ["need some fresh air", "fresh air"], object: "window"}

# Cue phrases of a demand whose need is not in `demands`. They mark the instruction as a demand
# (the LVLM may then propose an implied object that is not in the instruction's words), but the
# rule-based decomposer cannot answer it alone.
demand_cues: ["i need to", "i want to", "i need something", "i'm", "i am", "help", "i feel",
              "the room is"]

# --- Optional keys (issue 17). A lexicon without them behaves as before this issue. ---

# Words that do not occur in an object name but in a sentence (pronouns, question words, modal and
# auxiliary verbs). A primary target phrase that contains one is leftover words of a sentence the
# rules did not understand ("phone is dead where can i charge"): the `needs` below are tried, and
# if none matches the decomposition says "not understood" instead of searching for the phrase.
# Nouns that look like these words are left out on purpose ("can": trash can, watering can).
clause_words: ["i", "i'd", "i'm", "i've", "i'll", "im", "me", "we", "we're", "you", "you're",
               "he", "she", "they", "could", "would", "should", "will", "shall", "must",
               "want", "wants", "wanna", "need", "needs", "like", "where", "how", "what",
               "why", "when", "do", "does", "did", "don't", "doesn't", "can't", "cannot",
               "have", "has", "had", "am", "be", "been", "is", "are", "was", "were", "it",
               "it's", "there's", "let's", "to", "help", "feel", "feels", "feeling", "gonna", "got",
               "get", "going", "please", "something", "anything", "somewhere"]

# Needs -> objects (paper: T_impl), the wider demand lexicon. Used only when the phrase rules above
# do not understand the instruction (its primary would contain a clause word), so instructions
# they already understand are decomposed exactly as before. Each entry: `word_sets`, any of which
# matches when all its words occur in the instruction in any order ("phone dead" matches "my phone
# is dead"); a word matches itself and its plural; a word ending in "*" matches every word that
# starts with it ("charg*": charge, charging, charger). The most specific match (most words) wins;
# ties go to the earlier entry. `object` becomes the primary target (kind implied).
needs:
  - {word_sets: ["phone dead", "battery low", "battery empty", "battery dying", "charg*"],
     object: "charger"}
  - {word_sets: ["read* bed", "read* bit", "read* night", "read* while", "read* novel",
                 "read* magazine", "finish* chapter", "bedtime story"], object: "book"}
  - {word_sets: ["cook*", "pasta", "fry*", "boil* egg*", "make* soup"], object: "stove"}
  - {word_sets: ["heat* up", "warm* up leftover*", "reheat*", "popcorn"], object: "microwave"}
  - {word_sets: ["wrinkl*", "iron*", "crease*"], object: "iron"}
  - {word_sets: ["laundry", "wash* clothes", "dirty clothes", "wash* shirt*"],
     object: "washing machine"}
  - {word_sets: ["clothes dry*", "dry* clothes", "dry* laundry"], object: "dryer"}
  - {word_sets: ["listen* music", "play* song*", "listen* radio", "podcast*"], object: "speaker"}
  - {word_sets: ["wake* up", "wake* early", "set* alarm"], object: "alarm clock"}
  - {word_sets: ["how i look", "check* my look*", "my hair look*", "reflection"],
     object: "mirror"}
  - {word_sets: ["headache", "bandage*", "plaster*", "wound*", "sprain*"],
     object: "first aid kit"}
  - {word_sets: ["take* bath", "soak*", "bubble bath"], object: "bathtub"}
  - {word_sets: ["take* shower", "shower* quickly", "rinse off"], object: "shower"}
  - {word_sets: ["milk cold", "keep* cold", "cold drink", "starv*", "store* leftover*",
                 "ice cream", "chill* drink*"], object: "refrigerator"}
  - {word_sets: ["print*", "copy* document*", "scan* document*"], object: "printer"}
  - {word_sets: ["video game*", "watch* movie", "watch* film", "watch* show", "watch* match",
                 "see* match", "cartoon*"], object: "television"}
  - {word_sets: ["hair mess", "brush* hair", "comb* hair", "tangled hair"], object: "hairbrush"}
  - {word_sets: ["cut* paper", "cut* string", "cut* tape", "cut* ribbon"], object: "scissors"}
  - {word_sets: ["bak*", "roast*", "cake"], object: "oven"}
  - {word_sets: ["toast*", "bread crispy"], object: "toaster"}
  - {word_sets: ["boil* water", "make* tea", "kettle"], object: "kettle"}
  - {word_sets: ["wash* dishes", "dirty dishes", "load* dishes", "clean* plates"],
     object: "dishwasher"}
  - {word_sets: ["sweep*", "crumbs floor", "dusty floor"], object: "broom"}
  - {word_sets: ["hang* coat", "hang* jacket", "put* coat"], object: "coat rack"}
  - {word_sets: ["write* letter", "sign* form", "jot*", "write* shopping list"], object: "pen"}
  - {word_sets: ["send* email", "email*", "work* computer", "online", "browse*", "homework"],
     object: "laptop"}
  - {word_sets: ["chilly", "shiver*", "cold night", "warm* myself"], object: "blanket"}
  - {word_sets: ["get* rest", "exhausted", "sleep", "nap", "wiped out"], object: "bed"}
  - {word_sets: ["feet hurt", "legs hurt", "back hurt*", "sit*"], object: "chair"}
  - {word_sets: ["relax*", "put my feet up", "lounge*"], object: "sofa"}
  - {word_sets: ["phone call", "ring* my", "call* someone", "call* back"], object: "phone"}
  - {word_sets: ["spill*", "wipe* table", "wipe* counter", "dried up stain"],
     object: "paper towel"}
  - {word_sets: ["trash", "recycl*", "empty wrapper*", "throw* this"], object: "trash can"}
  - {word_sets: ["baby cry*", "child cry*", "kid* scared"], object: "teddy bear"}
  - {word_sets: ["sticky hands", "hands sticky", "rinse* hands", "wash* up"], object: "sink"}
  - {word_sets: ["stuffy", "air room", "let air in", "let* some air", "open* window"],
     object: "window"}
  - {word_sets: ["what time", "late it is", "time is it"], object: "clock"}
  - {word_sets: ["toilet", "pee", "loo"], object: "toilet"}
  - {word_sets: ["drink* water", "glass of water", "dehydrat*"], object: "water bottle"}
  - {word_sets: ["brighter", "dark in here", "turn* on light*", "light up"], object: "lamp"}
