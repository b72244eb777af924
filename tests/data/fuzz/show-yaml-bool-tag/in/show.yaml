show: !!bool x
