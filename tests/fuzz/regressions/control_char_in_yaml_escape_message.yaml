name: "\"
